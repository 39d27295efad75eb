#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_arithmetic : require
// See iface/area_integrate.h for the contract.
#include "iface/area_integrate.h"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;

// Each thread reads whole quads of pixels: a vec4 of the map, a uvec2 of the raster (four 16-bit class
// masks) and an ivec4 of labels, so every load moves 8 or 16 bytes. The scalar views of the same bindings
// read the chunk's last, incomplete quad.
layout(std430, set = 0, binding = AREA_BIND_MAP) readonly buffer MapQuads { vec4 map_quads[]; };
layout(std430, set = 0, binding = AREA_BIND_MAP) readonly buffer MapBuf { float map_values[]; };
layout(std430, set = 0, binding = AREA_BIND_RASTER) readonly buffer RasterQuads { uvec2 raster_quads[]; };
layout(std430, set = 0, binding = AREA_BIND_RASTER) readonly buffer RasterBuf { uint raster_words[]; };
layout(std430, set = 0, binding = AREA_BIND_LABELS) readonly buffer LabelQuads { ivec4 label_quads[]; };
layout(std430, set = 0, binding = AREA_BIND_LABELS) readonly buffer LabelBuf { int labels[]; };
layout(std430, set = 0, binding = AREA_BIND_PARTIALS) writeonly buffer PartialBuf { AreaPartial partials[]; };
layout(push_constant) uniform Push { AreaParams p; };

// One entry per subgroup (at most local_size of them, whatever the device's subgroup size).
shared float s_sum[gl_WorkGroupSize.x];
shared uint s_count[gl_WorkGroupSize.x];
shared uint s_valid[gl_WorkGroupSize.x];
shared ivec4 s_box[gl_WorkGroupSize.x];

// Row of linear pixel g: a float estimate corrected by whole rows (off by one at most for rows < 2^22),
// computed once per thread, not per pixel: an integer division runs lane by lane on a CPU driver.
uint row_of(uint g) {
  uint y = uint(float(g) * p.inv_width);
  while (y > 0u && y * p.width > g) y -= 1u;
  while ((y + 1u) * p.width <= g) y += 1u;
  return y;
}

// One thread's running result. The box's rows come from the smallest and largest region pixel index at the
// end, so no pixel's row is computed.
struct Acc {
  float sum;
  uint count, valid;
  uint g_min, g_max;  // linear index (in the image) of the first and last region pixel
  int x_min, x_max;
};

// Adds a quad whose first pixel is `g` (linear, in the image) at column `col`; `words` are its four class
// masks, `lab` its labels, `v` its map values; `live` is 0 for the pixels past the chunk's end.
void add_quad(inout Acc a, uint g, uint col, uvec2 words, ivec4 lab, vec4 v, uvec4 live) {
  const uvec4 bits = uvec4(words.x, words.x >> 16u, words.y, words.y >> 16u) & 0xffffu;
  uvec4 hit = uvec4(notEqual(bits & p.class_mask, uvec4(0u))) & live;
  if (p.use_labels != 0u) hit &= uvec4(equal(lab, ivec4(p.label_id)));
  const bool any_hit = (hit.x | hit.y | hit.z | hit.w) != 0u;
  const uint first_hit = hit.x != 0u ? 0u : hit.y != 0u ? 1u : hit.z != 0u ? 2u : 3u;
  const uint last_hit = hit.w != 0u ? 3u : hit.z != 0u ? 2u : hit.y != 0u ? 1u : 0u;
  if (col + 3u < p.width) {
    if (any_hit) {
      a.x_min = min(a.x_min, int(col + first_hit));
      a.x_max = max(a.x_max, int(col + last_hit));
    }
  } else {  // the quad runs over the row's end (width not a multiple of 4): its columns wrap
    for (uint j = 0u; j < 4u; ++j) {
      if (hit[j] == 0u) continue;
      const int x = int((col + j) % p.width);
      a.x_min = min(a.x_min, x);
      a.x_max = max(a.x_max, x);
    }
  }
  if (any_hit) {
    a.g_min = min(a.g_min, g + first_hit);
    a.g_max = max(a.g_max, g + last_hit);
  }
  a.count += hit.x + hit.y + hit.z + hit.w;
  // Finite test on the bits (exponent not all ones), so no driver's fast-math can fold it away.
  const uvec4 ok = hit & uvec4(notEqual(floatBitsToUint(v) & 0x7f800000u, uvec4(0x7f800000u)));
  a.valid += ok.x + ok.y + ok.z + ok.w;
  const vec4 kept = mix(vec4(0.0), v, notEqual(ok, uvec4(0u)));
  a.sum += (kept.x + kept.y) + (kept.z + kept.w);
}

void main() {
  const uint lid = gl_LocalInvocationID.x;
  const uint local_size = gl_WorkGroupSize.x;
  const uint group = gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x;
  const uint whole_quads = p.chunk_count / AREA_QUAD;
  const uint quad_count = (p.chunk_count + AREA_QUAD - 1u) / AREA_QUAD;
  const uint first = group * local_size * AREA_ITEMS_PER_THREAD;
  if (first >= quad_count) return;  // padding group of a 2D grid: uniform for the whole group

  // Each subgroup sweeps its own run of quads, its lanes on consecutive quads at every step: coalesced on a
  // GPU, and one forward stream per subgroup for a CPU driver's prefetcher. (Lanes of a local size that is
  // not a multiple of the subgroup size take the group's quads strided by the local size instead.)
  const bool by_subgroup = local_size % gl_SubgroupSize == 0u;
  const uint lane_stride = by_subgroup ? gl_SubgroupSize : local_size;
  const uint lane_first = by_subgroup ? first + gl_SubgroupID * gl_SubgroupSize * AREA_ITEMS_PER_THREAD +
                                            gl_SubgroupInvocationID
                                      : first + lid;
  // The column of the thread's current quad, advanced by its stride (mod width) from one division.
  const uint stride_x = (lane_stride * AREA_QUAD) % p.width;
  uint col = (p.chunk_first + lane_first * AREA_QUAD) % p.width;
  Acc a = Acc(0.0, 0u, 0u, 0xffffffffu, 0u, 0x7fffffff, -1);
  const uvec4 all_live = uvec4(1u);
  uint q = lane_first;
  for (uint i = 0u; i < AREA_ITEMS_PER_THREAD && q < whole_quads; ++i) {
    const ivec4 lab = p.use_labels != 0u ? label_quads[q] : ivec4(0);
    add_quad(a, p.chunk_first + q * AREA_QUAD, col, raster_quads[q], lab, map_quads[q], all_live);
    q += lane_stride;
    col += stride_x;
    if (col >= p.width) col -= p.width;
  }
  if (q == whole_quads && whole_quads < quad_count && q < lane_first + AREA_ITEMS_PER_THREAD * lane_stride) {
    // The chunk's last quad, 1-3 pixels, read by the scalar views.
    const uint px = q * AREA_QUAD;
    const uint n = p.chunk_count - px;
    const uvec2 words = uvec2(raster_words[q * 2u], n > 2u ? raster_words[q * 2u + 1u] : 0u);
    ivec4 lab = ivec4(0);
    vec4 v = vec4(0.0);
    for (uint j = 0u; j < n; ++j) {
      if (p.use_labels != 0u) lab[j] = labels[px + j];
      v[j] = map_values[px + j];
    }
    add_quad(a, p.chunk_first + px, col, words, lab, v, uvec4(lessThan(uvec4(0u, 1u, 2u, 3u), uvec4(n))));
  }
  ivec4 box = ivec4(0x7fffffff, 0x7fffffff, -1, -1);
  if (a.count > 0u) box = ivec4(a.x_min, int(row_of(a.g_min)), a.x_max, int(row_of(a.g_max)));

  // Reduce within each subgroup, then thread 0 adds the subgroups' results in subgroup order.
  const float sum = subgroupAdd(a.sum);
  const uint count = subgroupAdd(a.count);
  const uint valid = subgroupAdd(a.valid);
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
