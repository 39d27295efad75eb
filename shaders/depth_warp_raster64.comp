#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
// See iface/depth_warp.h: the raster dispatch in one pass, on devices with 64-bit buffer atomics. Each
// covered pixel takes atomicMin of (key << 32 | triangle): the least key and, among equal keys, the least
// triangle, which is what the two 32-bit passes decide.
#include "iface/depth_warp.h"
#include "depth_warp_tri.glsl"

layout(std430, set = 0, binding = DWR_BIND_KEYS) buffer KeyBuf { uint64_t keyed[]; };

#include "depth_warp_cover.glsl"

void covered_pixel(uint px, uint key, uint t) { atomicMin(keyed[px], (uint64_t(key) << 32) | uint64_t(t)); }
