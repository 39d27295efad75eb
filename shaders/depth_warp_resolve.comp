#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/depth_warp.h: the resolve dispatch. Each thread resolves one quad (four consecutive pixels of the
// flat image): the winners read as whole vectors (one uvec4, or two of raster64's 64-bit entries) and the
// four depths written as one vec4 (lavapipe pays per load and store instruction, not per byte); each depth
// from one read of its triangle's plane (depth_plane, written by the raster). The image's
// last, incomplete quad goes through the scalar views.
#include "iface/depth_warp.h"
#include "depth_warp_tri.glsl"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;
layout(std430, set = 0, binding = DWV_BIND_PLANES) readonly buffer PlaneBuf { vec4 planes[]; };
layout(std430, set = 0, binding = DWV_BIND_WINNER) readonly buffer WinQuads { uvec4 winner_quads[]; };
layout(std430, set = 0, binding = DWV_BIND_WINNER) readonly buffer WinBuf { uint winner[]; };
layout(std430, set = 0, binding = DWV_BIND_DEPTH) writeonly buffer DepthQuads { vec4 depth_quads[]; };
layout(std430, set = 0, binding = DWV_BIND_DEPTH) writeonly buffer DepthBuf { float depth[]; };
layout(push_constant) uniform Push { DepthResolveParams p; };

// Depth at pixel centre (x, y) of winning triangle t; 0 where none won.
float depth_at(uint t, uint x, uint y) { return t == DW_NONE ? 0.0 : plane_depth(planes[t], x, y); }

void main() {
  const uint quad = (gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  const uint pixels = p.out_width * p.out_height;
  const uint first = quad * 4u;
  if (first >= pixels) return;
  const uint y = row_quotient(first, p.out_width), x = first - y * p.out_width;
  // The quad's four pixels: columns x..x+3, wrapping to the next row where the width is not a multiple of 4.
  uvec4 cols = uvec4(x) + uvec4(0u, 1u, 2u, 3u), rows = uvec4(y);
  const bvec4 wrap = greaterThanEqual(cols, uvec4(p.out_width));
  cols -= mix(uvec4(0u), uvec4(p.out_width), wrap);
  rows += mix(uvec4(0u), uvec4(1u), wrap);
  if (first + 4u <= pixels) {
    uvec4 t;
    if (p.winner_words == 2u) {  // 64-bit entries: the triangle is each entry's low word
      const uvec4 w01 = winner_quads[2u * quad], w23 = winner_quads[2u * quad + 1u];
      t = uvec4(w01.x, w01.z, w23.x, w23.z);
    } else {
      t = winner_quads[quad];
    }
    depth_quads[quad] = vec4(depth_at(t.x, cols.x, rows.x), depth_at(t.y, cols.y, rows.y),
                             depth_at(t.z, cols.z, rows.z), depth_at(t.w, cols.w, rows.w));
    return;
  }
  for (uint k = 0u; k < 4u && first + k < pixels; ++k)
    depth[first + k] = depth_at(winner[(first + k) * p.winner_words], cols[k], rows[k]);
}
