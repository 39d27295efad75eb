// The raster dispatch's body, shared by depth_warp_raster and depth_warp_raster64: one thread per triangle,
// covering the pixel centres of its box. The including shader declares its z-buffer and defines
// covered_pixel(px, key, t), called once for each output pixel px whose centre triangle t covers.
layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;
layout(std430, set = 0, binding = DWR_BIND_VERTS) readonly buffer VertBuf { vec4 verts[]; };
layout(std430, set = 0, binding = DWR_BIND_PLANES) writeonly buffer PlaneBuf { vec4 planes[]; };
layout(push_constant) uniform Push { DepthRasterParams p; };

void covered_pixel(uint px, uint key, uint t);

// Row by row over the triangle's box; the three edge functions are stepped by exact integer increments, so
// each holds the value edge() gives at that pixel centre.
void raster_triangle(Tri tri, uint out_w, uint t) {
  const ivec2 q0 = ivec2(tri.x0, tri.y0) * DW_SUBPIXEL - tri.lo;
  const ivec3 step_x = -DW_SUBPIXEL * ivec3(tri.c.y - tri.b.y, tri.a.y - tri.c.y, tri.b.y - tri.a.y);
  const ivec3 step_y = DW_SUBPIXEL * ivec3(tri.c.x - tri.b.x, tri.a.x - tri.c.x, tri.b.x - tri.a.x);
  const bvec3 owns = bvec3(owns_edge(tri.b, tri.c), owns_edge(tri.c, tri.a), owns_edge(tri.a, tri.b));
  ivec3 row_e = ivec3(edge(tri.b, tri.c, q0), edge(tri.c, tri.a, q0), edge(tri.a, tri.b, q0));
  uint row_px = uint(tri.y0) * out_w + uint(tri.x0);
  for (int y = tri.y0; y <= tri.y1; ++y, row_e += step_y, row_px += out_w) {
    ivec3 e = row_e;
    uint px = row_px;
    for (int x = tri.x0; x <= tri.x1; ++x, e += step_x, ++px) {
      if (covers(e.x, owns.x) && covers(e.y, owns.y) && covers(e.z, owns.z)) covered_pixel(px, tri.key, t);
    }
  }
}

void main() {
  const uint t = (gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  if (p.depth_width < 2u || p.depth_height < 2u) return;
  const uint triangles = 2u * (p.depth_width - 1u) * (p.depth_height - 1u);
  if (t >= triangles) return;
  const uvec3 vi = triangle_vertices(t, p.depth_width);
  const vec4 v0 = verts[vi.x], v1 = verts[vi.y], v2 = verts[vi.z];
  Tri tri;
  if (!setup_triangle(v0, v1, v2, p.edge_abs_mm, p.edge_rel, p.out_width, p.out_height, tri)) return;
  if (p.pass == 1u) planes[t] = depth_plane(v0, v1, v2, tri);
  raster_triangle(tri, p.out_width, t);
}
