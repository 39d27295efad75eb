#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/depth_warp.h: the resolve dispatch.
#include "iface/depth_warp.h"
#include "depth_warp_tri.glsl"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;
layout(std430, set = 0, binding = DWV_BIND_VERTS) readonly buffer VertBuf { vec4 verts[]; };
layout(std430, set = 0, binding = DWV_BIND_WINNER) readonly buffer WinBuf { uint winner[]; };
layout(std430, set = 0, binding = DWV_BIND_DEPTH) writeonly buffer DepthBuf { float depth[]; };
layout(push_constant) uniform Push { DepthResolveParams p; };

void main() {
  const uint px = (gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  if (px >= p.out_width * p.out_height) return;
  const uint t = winner[px];
  if (t == DW_NONE) {
    depth[px] = 0.0;
    return;
  }
  const uvec3 vi = triangle_vertices(t, p.depth_width);
  const vec4 v0 = verts[vi.x], v1 = verts[vi.y], v2 = verts[vi.z];
  // Which triangle covers the pixel was decided on snapped integer vertices; its depth is interpolated on
  // the unsnapped positions (relative to v0), so snapping never moves a depth (it would by |dz/dpx| / 32 on
  // steep surfaces). Barycentrics are orientation-independent ratios of signed areas.
  precise const vec2 b = v1.xy - v0.xy, c = v2.xy - v0.xy;
  precise const vec2 q = vec2(float(px % p.out_width), float(px / p.out_width)) - v0.xy;
  precise const float area = b.x * c.y - b.y * c.x;
  precise const float wb = (q.x * c.y - q.y * c.x) / area, wc = (b.x * q.y - b.y * q.x) / area;
  precise const float inv = (1.0 - wb - wc) / v0.z + wb / v1.z + wc / v2.z;  // 1/z is affine on a plane
  depth[px] = 1.0 / inv;
}
