#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/depth_warp.h: the raster dispatch (pass 1 keys, pass 2 winners).
#include "iface/depth_warp.h"
#include "depth_warp_tri.glsl"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;
layout(std430, set = 0, binding = DWR_BIND_VERTS) readonly buffer VertBuf { vec4 verts[]; };
layout(std430, set = 0, binding = DWR_BIND_KEYS) coherent buffer KeyBuf { uint keys[]; };
layout(std430, set = 0, binding = DWR_BIND_WINNER) buffer WinBuf { uint winner[]; };
layout(push_constant) uniform Push { DepthRasterParams p; };

void main() {
  const uint t = (gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  if (p.depth_width < 2u || p.depth_height < 2u) return;
  const uint triangles = 2u * (p.depth_width - 1u) * (p.depth_height - 1u);
  if (t >= triangles) return;
  const uvec3 vi = triangle_vertices(t, p.depth_width);
  const vec4 v0 = verts[vi.x], v1 = verts[vi.y], v2 = verts[vi.z];
  if (v0.w == 0.0 || v1.w == 0.0 || v2.w == 0.0) return;
  const float zmin = min(v0.z, min(v1.z, v2.z)), zmax = max(v0.z, max(v1.z, v2.z));
  if (zmax - zmin > p.edge_abs_mm + p.edge_rel * zmin) return;  // spans a depth discontinuity
  const vec2 far = max(abs(v0.xy), max(abs(v1.xy), abs(v2.xy)));
  if (max(far.x, far.y) > DW_MAX_COORD) return;  // would overflow the fixed-point grid
  ivec2 a = snap(v0.xy), b = snap(v1.xy), c = snap(v2.xy);
  const ivec2 lo = min(a, min(b, c)), hi = max(a, max(b, c));
  if (hi.x - lo.x > DW_MAX_TRIANGLE_PX * DW_SUBPIXEL || hi.y - lo.y > DW_MAX_TRIANGLE_PX * DW_SUBPIXEL) return;
  a -= lo;
  b -= lo;
  c -= lo;
  int area = edge(a, b, c);
  if (area == 0) return;
  if (area < 0) {
    const ivec2 s = b;
    b = c;
    c = s;
  }
  // Pixel centres (integers) inside the box, clamped to the image.
  // (>> on a negative int rounds towards -inf, as wanted for vertices left of or above the image.)
  const int x0 = max(0, (lo.x + DW_SUBPIXEL - 1) >> DW_SUBPIXEL_BITS), x1 = min(int(p.out_width) - 1, hi.x >> DW_SUBPIXEL_BITS);
  const int y0 = max(0, (lo.y + DW_SUBPIXEL - 1) >> DW_SUBPIXEL_BITS), y1 = min(int(p.out_height) - 1, hi.y >> DW_SUBPIXEL_BITS);
  const uint key = floatBitsToUint(zmin);
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const ivec2 q = ivec2(x, y) * DW_SUBPIXEL - lo;
      if (!covers(edge(b, c, q), b, c) || !covers(edge(c, a, q), c, a) || !covers(edge(a, b, q), a, b)) continue;
      const uint px = uint(y) * p.out_width + uint(x);
      if (p.pass == 1u) atomicMin(keys[px], key);
      else if (keys[px] == key) atomicMin(winner[px], t);
    }
  }
}
