// Triangle setup shared by depth_warp_raster and depth_warp_resolve (mirrored in kernels-ref/depth_warp.cpp).
// Triangle t of a depth image w pixels wide: quad q = t / 2 at (q % (w-1), q / (w-1)); half 0 is
// (p00, p10, p11), half 1 is (p00, p11, p01).
uvec3 triangle_vertices(uint t, uint w) {
  const uint q = t >> 1u;
  const uint p00 = (q / (w - 1u)) * w + q % (w - 1u);
  return (t & 1u) == 0u ? uvec3(p00, p00 + 1u, p00 + w + 1u) : uvec3(p00, p00 + w + 1u, p00 + w);
}

ivec2 snap(vec2 uv) { return ivec2(floor(uv * float(DW_SUBPIXEL) + 0.5)); }

// Edge function of p against the directed edge a -> b (coordinates relative to the triangle's box).
int edge(ivec2 a, ivec2 b, ivec2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); }

// The tie rule: a pixel centre exactly on edge a -> b belongs to this triangle when the edge runs up, or runs
// right horizontally. The neighbour sharing the edge runs it the other way, so exactly one of them takes it.
bool owns_edge(ivec2 a, ivec2 b) { return (b.y - a.y) < 0 || ((b.y - a.y) == 0 && (b.x - a.x) > 0); }

bool covers(int w, ivec2 a, ivec2 b) { return w > 0 || (w == 0 && owns_edge(a, b)); }
