#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/area_integrate.h for the contract.
#include "iface/area_integrate.h"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;

layout(std430, set = 0, binding = AREA_BIND_MAP) readonly buffer MapBuf { float map_values[]; };
layout(std430, set = 0, binding = AREA_BIND_RASTER) readonly buffer RasterBuf { uint raster_words[]; };
layout(std430, set = 0, binding = AREA_BIND_LABELS) readonly buffer LabelBuf { int labels[]; };
layout(std430, set = 0, binding = AREA_BIND_PARTIALS) writeonly buffer PartialBuf { AreaPartial partials[]; };
layout(push_constant) uniform Push { AreaParams p; };

shared float s_sum[gl_WorkGroupSize.x];
shared uint s_count[gl_WorkGroupSize.x];
shared uint s_valid[gl_WorkGroupSize.x];
shared ivec4 s_box[gl_WorkGroupSize.x];

// Finite test on the bits, so no driver's fast-math can fold it away.
bool is_finite(float v) { return (floatBitsToUint(v) & 0x7f800000u) != 0x7f800000u; }

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint local_size = gl_WorkGroupSize.x;
  const uint group = gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x;
  const uint block = local_size * AREA_ITEMS_PER_THREAD;
  const uint first = group * block;
  if (first >= p.chunk_count) return;  // padding group of a 2D grid: uniform for the whole group

  float sum = 0.0;
  uint count = 0u;
  uint valid = 0u;
  ivec4 box = ivec4(0x7fffffff, 0x7fffffff, -1, -1);
  for (uint i = 0u; i < AREA_ITEMS_PER_THREAD; ++i) {
    const uint q = first + i * local_size + lid;
    if (q >= p.chunk_count) break;
    const uint bits = (raster_words[q >> 1u] >> ((q & 1u) * 16u)) & 0xffffu;
    bool hit = (bits & p.class_mask) != 0u;
    if (hit && p.use_labels != 0u) hit = labels[q] == p.label_id;
    if (!hit) continue;
    const uint g = p.chunk_first + q;
    const ivec2 xy = ivec2(int(g % p.width), int(g / p.width));
    box = ivec4(min(box.xy, xy), max(box.zw, xy));
    count += 1u;
    const float v = map_values[q];
    if (is_finite(v)) {
      sum += v;
      valid += 1u;
    }
  }
  s_sum[lid] = sum;
  s_count[lid] = count;
  s_valid[lid] = valid;
  s_box[lid] = box;
  barrier();
  // Fixed-order tree: the same inputs give the same float sum on every run of a device.
  for (uint stride = local_size >> 1u; stride > 0u; stride >>= 1u) {
    if (lid < stride) {
      s_sum[lid] += s_sum[lid + stride];
      s_count[lid] += s_count[lid + stride];
      s_valid[lid] += s_valid[lid + stride];
      const ivec4 a = s_box[lid];
      const ivec4 b = s_box[lid + stride];
      s_box[lid] = ivec4(min(a.xy, b.xy), max(a.zw, b.zw));
    }
    barrier();
  }
  if (lid == 0u) {
    AreaPartial r;
    r.sum = s_sum[0];
    r.count = s_count[0];
    r.valid_count = s_valid[0];
    r.pad = 0u;
    r.min_x = s_box[0].x;
    r.min_y = s_box[0].y;
    r.max_x = s_box[0].z;
    r.max_y = s_box[0].w;
    partials[p.partial_first + group] = r;
  }
}
