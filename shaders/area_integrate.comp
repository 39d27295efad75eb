#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
// See iface/area_integrate.h for the contract.
#include "iface/area_integrate.h"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;

layout(std430, set = 0, binding = AREA_BIND_MAP) readonly buffer MapBuf { float map_values[]; };
layout(std430, set = 0, binding = AREA_BIND_RASTER) readonly buffer RasterBuf { uint raster_words[]; };
layout(std430, set = 0, binding = AREA_BIND_LABELS) readonly buffer LabelBuf { int labels[]; };
layout(std430, set = 0, binding = AREA_BIND_PARTIALS) writeonly buffer PartialBuf { AreaPartial partials[]; };
layout(push_constant) uniform Push { AreaParams p; };

// One entry per subgroup (at most local_size of them, whatever the device's subgroup size).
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
  // Reduce within each subgroup, then thread 0 adds the subgroups' results in subgroup order.
  sum = subgroupAdd(sum);
  count = subgroupAdd(count);
  valid = subgroupAdd(valid);
  box = ivec4(subgroupMin(box.xy), subgroupMax(box.zw));
  if (subgroupElect()) {
    s_sum[gl_SubgroupID] = sum;
    s_count[gl_SubgroupID] = count;
    s_valid[gl_SubgroupID] = valid;
    s_box[gl_SubgroupID] = box;
  }
  barrier();
  if (lid == 0u) {
    AreaPartial r;
    r.sum = 0.0;
    r.count = 0u;
    r.valid_count = 0u;
    r.pad = 0u;
    ivec4 b = ivec4(0x7fffffff, 0x7fffffff, -1, -1);
    for (uint i = 0u; i < gl_NumSubgroups; ++i) {
      r.sum += s_sum[i];
      r.count += s_count[i];
      r.valid_count += s_valid[i];
      b = ivec4(min(b.xy, s_box[i].xy), max(b.zw, s_box[i].zw));
    }
    r.min_x = b.x;
    r.min_y = b.y;
    r.max_x = b.z;
    r.max_y = b.w;
    partials[p.partial_first + group] = r;
  }
}
