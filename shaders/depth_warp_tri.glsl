// Triangle setup shared by depth_warp_raster, depth_warp_raster64 and depth_warp_resolve (mirrored in
// kernels-ref/depth_warp.cpp).

// n / d for a quotient below 2^16 (an image row): a float division, corrected to the exact quotient (the float
// estimate is off by at most one there). Lavapipe divides integers lane by lane.
uint row_quotient(uint n, uint d) {
  uint q = uint(float(n) / float(d));
  if (q * d > n) --q;
  else if ((q + 1u) * d <= n) ++q;
  return q;
}

// Triangle t of a depth image w pixels wide: quad q = t / 2 at (q % (w-1), q / (w-1)); half 0 is
// (p00, p10, p11), half 1 is (p00, p11, p01).
uvec3 triangle_vertices(uint t, uint w) {
  const uint q = t >> 1u;
  const uint d = w - 1u;
  const uint row = row_quotient(q, d);  // the quad's row
  const uint p00 = row * w + (q - row * d);
  return (t & 1u) == 0u ? uvec3(p00, p00 + 1u, p00 + w + 1u) : uvec3(p00, p00 + w + 1u, p00 + w);
}

ivec2 snap(vec2 uv) { return ivec2(floor(uv * float(DW_SUBPIXEL) + 0.5)); }

// Edge function of p against the directed edge a -> b (coordinates relative to the triangle's box).
int edge(ivec2 a, ivec2 b, ivec2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); }

// The tie rule: a pixel centre exactly on edge a -> b belongs to this triangle when the edge runs up, or runs
// right horizontally. The neighbour sharing the edge runs it the other way, so exactly one of them takes it.
bool owns_edge(ivec2 a, ivec2 b) { return (b.y - a.y) < 0 || ((b.y - a.y) == 0 && (b.x - a.x) > 0); }

// Edge value w covers the pixel centre: inside, or on the edge and the edge owns its ties (owns_edge).
bool covers(int w, bool owns) { return w > 0 || (w == 0 && owns); }

// A triangle ready to raster: its snapped corners relative to `lo` (counter-clockwise), the pixel centres of
// its box clamped to the image, and its key (the bits of its nearest vertex depth: positive floats order as
// uints).
struct Tri {
  ivec2 a, b, c, lo;
  int x0, x1, y0, y1;
  uint key;
};

// False when the triangle is refused: an invalid vertex, a depth discontinuity, too far out, too large, or
// degenerate.
bool setup_triangle(vec4 v0, vec4 v1, vec4 v2, float edge_abs_mm, float edge_rel, uint out_w, uint out_h,
                    out Tri tri) {
  if (v0.w == 0.0 || v1.w == 0.0 || v2.w == 0.0) return false;
  const float zmin = min(v0.z, min(v1.z, v2.z)), zmax = max(v0.z, max(v1.z, v2.z));
  if (zmax - zmin > edge_abs_mm + edge_rel * zmin) return false;  // spans a depth discontinuity
  const vec2 far = max(abs(v0.xy), max(abs(v1.xy), abs(v2.xy)));
  if (max(far.x, far.y) > DW_MAX_COORD) return false;  // would overflow the fixed-point grid
  ivec2 a = snap(v0.xy), b = snap(v1.xy), c = snap(v2.xy);
  const ivec2 lo = min(a, min(b, c)), hi = max(a, max(b, c));
  if (hi.x - lo.x > DW_MAX_TRIANGLE_PX * DW_SUBPIXEL || hi.y - lo.y > DW_MAX_TRIANGLE_PX * DW_SUBPIXEL) return false;
  a -= lo;
  b -= lo;
  c -= lo;
  const int area = edge(a, b, c);
  if (area == 0) return false;
  tri.a = a;
  tri.b = area < 0 ? c : b;
  tri.c = area < 0 ? b : c;
  tri.lo = lo;
  // Pixel centres (integers) inside the box, clamped to the image.
  // (>> on a negative int rounds towards -inf, as wanted for vertices left of or above the image.)
  tri.x0 = max(0, (lo.x + DW_SUBPIXEL - 1) >> DW_SUBPIXEL_BITS);
  tri.x1 = min(int(out_w) - 1, hi.x >> DW_SUBPIXEL_BITS);
  tri.y0 = max(0, (lo.y + DW_SUBPIXEL - 1) >> DW_SUBPIXEL_BITS);
  tri.y1 = min(int(out_h) - 1, hi.y >> DW_SUBPIXEL_BITS);
  tri.key = floatBitsToUint(zmin);
  return true;
}

// 1/z over the triangle as an affine function of the pixel centre, for the resolve: (d/dx, d/dy, its value at
// an anchor pixel, the anchor's column | row << 16 as bits). 1/z is affine on a plane; the gradient comes
// from barycentrics of the unsnapped vertices (orientation-independent ratios of signed areas), so snapping
// never moves a depth (it would by |dz/dpx| / 32 on steep surfaces). The anchor is the box's first pixel
// centre, so the resolve steps a few pixels from it and loses no precision far from the image origin.
vec4 depth_plane(vec4 v0, vec4 v1, vec4 v2, Tri tri) {
  precise const vec2 b = v1.xy - v0.xy, c = v2.xy - v0.xy;
  precise const float area = b.x * c.y - b.y * c.x;
  precise const float i0 = 1.0 / v0.z, d1 = 1.0 / v1.z - i0, d2 = 1.0 / v2.z - i0;
  precise const vec2 g = vec2(c.y * d1 - b.y * d2, b.x * d2 - c.x * d1) / area;
  const uvec2 anchor = uvec2(tri.x0, tri.y0);  // clamped to the image: 0 <= column, row < 2^16
  precise const float at = i0 + dot(g, vec2(anchor) - v0.xy);
  return vec4(g, at, uintBitsToFloat(anchor.x | (anchor.y << 16u)));
}

// The depth at pixel centre (x, y) from its winning triangle's plane.
float plane_depth(vec4 plane, uint x, uint y) {
  const uint anchor = floatBitsToUint(plane.w);
  precise const vec2 d = vec2(ivec2(x, y) - ivec2(anchor & 0xffffu, anchor >> 16u));
  precise const float inv = plane.z + dot(plane.xy, d);
  return 1.0 / inv;
}
