// The shim that lets one interface header be read by GLSL and by C++ (engine, kernels-ref, tests).
// Conventions for every kernel:
//   - one descriptor set (set 0) of storage buffers only, binding indices declared in the kernel's header;
//   - parameters travel as push constants: one struct per kernel, at most 128 bytes (the Vulkan minimum
//     guarantee for maxPushConstantsSize), its size static_asserted on the C++ side;
//   - the work-group size is specialization constant 0, with a default the header names.
#ifndef DEFECTMAP_IFACE_COMMON_H
#define DEFECTMAP_IFACE_COMMON_H

#ifdef __cplusplus
#include <cstdint>
#define DM_IFACE_BEGIN namespace dm::iface {
#define DM_IFACE_END }
#define DM_CONST inline constexpr
DM_IFACE_BEGIN
using uint = std::uint32_t;
// std430 layouts of GLSL's vectors as they appear in buffers and push constants.
struct alignas(8) vec2 {
  float x, y;
};
struct alignas(16) vec4 {
  float x, y, z, w;
};
DM_IFACE_END
#else
#define DM_IFACE_BEGIN
#define DM_IFACE_END
#define DM_CONST const
#endif

DM_IFACE_BEGIN
// Specialization constant id of the work-group size (local_size_x) in every kernel.
DM_CONST uint SPEC_LOCAL_SIZE_X = 0u;
// Largest push-constant block any kernel may use, in bytes.
DM_CONST uint MAX_PUSH_BYTES = 128u;
DM_IFACE_END

#endif
