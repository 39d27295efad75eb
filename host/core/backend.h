// The kernels a run computes with (DESIGN.md: one backend object per run): on a Vulkan device, or on their
// reference twins in kernels-ref/ (no Vulkan at all). The stages call the backend and never choose between
// the two themselves. Each kernel's pipeline is built once, at its first use, and kept for the run.
// Threading: any thread may call; the device backend serializes its calls (one queue), the reference runs them
// in the calling thread. Validation: with the Khronos layer on, every error the device reports is kept, and
// requireNoValidationErrors() turns them into a failure (a run fails rather than finishing on a misused API).
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "iface/area_integrate.h"
#include "iface/depth_warp.h"
#include "iface/project_vote.h"
#include "iface/scale_map.h"

namespace dm::engine {
class Context;
struct ContextOptions;
}  // namespace dm::engine

namespace dm {

// depth_warp then scale_map, for one depth-camera -> RGB-camera rig.
struct AlignParams {
  iface::DepthProjectParams project;
  float edgeAbsMm = 10, edgeRel = 0;  // depth_warp's triangle refusal across depth discontinuities
  iface::ScaleMapParams scale;
};

struct DepthAndArea {
  std::vector<float> depth;  // mm in the RGB camera frame, 0 = none (depth_warp)
  std::vector<float> area;   // tilt-aware footprint (mm²), NaN = none (scale_map; sx = d/fx and sy = d/fy derive
                             // from the depth exactly, so they are not carried)
};

// One rig's alignment: its ray maps live where the kernels run (uploaded once).
class AlignKernel {
 public:
  virtual ~AlignKernel() = default;
  // `depth`: the depth image in the depth camera's units (0 = none).
  virtual DepthAndArea run(std::span<const std::uint16_t> depth) = 0;
};

// One voting pass: points (and tracks) uploaded once, batches of views added, counts kept where the kernel runs.
class VoteKernel {
 public:
  virtual ~VoteKernel() = default;
  virtual void add(std::span<const iface::ViewRecord> views, std::span<const std::uint32_t> maskWords,
                   std::span<const float> depths, std::span<const iface::VoteTask> tasks) = 0;
  virtual std::vector<std::uint32_t> counts() = 0;  // N * PV_COUNTS
  virtual double kernelSeconds() const = 0;         // device time of the batches so far (timestamps; 0 unknown)
};

class Backend {
 public:
  // `spec`: auto | gpu | lavapipe | ref | a device index (device_choice.h); "ref" opens no Vulkan at all;
  // empty: $DEFECTMAP_DEVICE, else auto. The device backend owns its Context (validation from
  // DEFECTMAP_VALIDATION, as ContextOptions says). Throws std::invalid_argument for a spec of no such form.
  static std::unique_ptr<Backend> open(const std::string& spec);
  // The spec a run uses: `given` (--device or the config), else $DEFECTMAP_DEVICE, else "auto".
  static std::string resolveSpec(const std::string& given);
  // Whether `spec` has one of the forms above (not whether such a device exists).
  static bool validSpec(const std::string& spec);
  // On a context someone else owns (the tests' shared one); the context must outlive the backend.
  static std::unique_ptr<Backend> onDevice(engine::Context& ctx);
  static std::unique_ptr<Backend> reference();

  virtual ~Backend() = default;
  virtual std::string description() const = 0;       // for logs and run.json
  virtual engine::Context* context() const = 0;      // nullptr for the reference
  bool onGpu() const { return context() != nullptr; }
  // Bytes one storage binding may span (the device's range; unlimited for the reference).
  virtual std::uint64_t maxBindingBytes() const = 0;

  virtual std::unique_ptr<AlignKernel> align(const AlignParams& params, std::span<const iface::vec2> depthRays,
                                             std::span<const iface::vec2> outRays) = 0;
  virtual std::unique_ptr<VoteKernel> vote(std::span<const iface::vec4> points,
                                           std::span<const std::uint32_t> trackOffsets,
                                           std::span<const std::uint32_t> trackViews) = 0;
  virtual iface::AreaResult integrate(const iface::AreaImage& image, const iface::AreaQuery& query) = 0;

  // Throws std::runtime_error naming `during` and the first message when the validation layer reported an error.
  virtual void requireNoValidationErrors(const std::string& during) const = 0;
};

}  // namespace dm
