#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/scale_map.h.
#include "iface/scale_map.h"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;
layout(std430, set = 0, binding = SM_BIND_DEPTH) readonly buffer DepthBuf { float depth[]; };
layout(std430, set = 0, binding = SM_BIND_RAYS) readonly buffer RayBuf { vec2 rays[]; };
layout(std430, set = 0, binding = SM_BIND_SX) writeonly buffer SxBuf { float sx[]; };
layout(std430, set = 0, binding = SM_BIND_SY) writeonly buffer SyBuf { float sy[]; };
layout(std430, set = 0, binding = SM_BIND_AREA) writeonly buffer AreaBuf { float area[]; };
// The same buffers as quads of four pixels, for the quad walk (rows a multiple of 4 pixels long).
layout(std430, set = 0, binding = SM_BIND_DEPTH) readonly buffer DepthQuads { vec4 depth_quads[]; };
layout(std430, set = 0, binding = SM_BIND_RAYS) readonly buffer RayQuads { vec4 ray_quads[]; };  // 2 per quad
layout(std430, set = 0, binding = SM_BIND_SX) writeonly buffer SxQuads { vec4 sx_quads[]; };
layout(std430, set = 0, binding = SM_BIND_SY) writeonly buffer SyQuads { vec4 sy_quads[]; };
layout(std430, set = 0, binding = SM_BIND_AREA) writeonly buffer AreaQuads { vec4 area_quads[]; };
layout(push_constant) uniform Push { ScaleMapParams p; };

// A pixel's differences reach step pixels either way, so the pixels k = step apart form lattices that need
// nothing from one another: (phase_x + i k, phase_y + j k). Each thread takes a block of its lattice,
// SM_BLOCK_COLS columns by SM_BLOCK_ROWS rows, and walks it row by row holding three lattice rows (the one
// above, the row, the one below) with a lattice column either side. Every pixel it reads is read once by
// it, and serves as centre and as the neighbour of the four pixels around it, instead of being read five
// times. Consecutive threads take consecutive phases, so their reads are consecutive pixels (k >= the
// subgroup size) or lattice rows next to one another.
const uint COLS = SM_BLOCK_COLS;
const uint ROWS = SM_BLOCK_ROWS;
// The Row below holds exactly 4 columns, written out; another SM_BLOCK_COLS fails to compile here (an array
// of negative size) rather than leaving columns unwritten.
shared float block_cols_must_be_4[COLS == 4u ? 1 : -1];

float nan_value() { return uintBitsToFloat(0x7fc00000u); }

// One lattice point as read: depth (0 outside the image or where there is none) and ray (NaN outside).
struct Point {
  float d;
  vec2 ray;
};

Point read_point(int x, int y) {
  const bool inside = x >= 0 && y >= 0 && x < int(p.width) && y < int(p.height);
  const uint i = inside ? uint(y) * p.width + uint(x) : 0u;  // always in bounds, never conditional
  const float d = depth[i];
  const vec2 r = rays[i];
  return Point(inside ? d : 0.0, inside ? r : vec2(nan_value()));
}

// Difference over the pair (fwd, back) around the centre c: central when both are usable, one-sided when
// one is; `ok` false when neither is. Unscaled: the footprint takes the direction of the surface normal
// from the point chords (their cross product), which their lengths do not change.
vec3 chord(bool use_f, bool use_b, vec3 f, vec3 b, vec3 c, out bool ok) {
  ok = use_f || use_b;
  return (use_f ? f : c) - (use_b ? b : c);
}
// The ray map's difference per pixel (for its Jacobian): over 2 k pixels when central, k when one-sided.
vec2 chord2(bool use_f, bool use_b, vec2 f, vec2 b, vec2 c, float inv_k, out bool ok) {
  ok = use_f || use_b;
  return ((use_f ? f : c) - (use_b ? b : c)) * (use_f && use_b ? 0.5 * inv_k : inv_k);
}

bool usable(Point n, float d, float tol) { return n.d > 0.0 && abs(n.d - d) <= tol; }
vec3 point_of(Point n) { return n.d * vec3(n.ray, 1.0); }

// The tilt-aware footprint of centre c from its neighbours k pixels away along x (xf, xb) and y (yf, yb);
// inv_k = 1 / k.
float footprint(Point c, Point xf, Point xb, Point yf, Point yb, float inv_k) {
  const float d = c.d;
  const float tol = p.edge_abs_mm + p.edge_rel * d;
  bool ok_u, ok_v;
  // The chords lie in the surface, so their cross product gives its normal without the finite-difference bias
  // of their lengths; the footprint on that tangent plane is d² / (|n . (x, y, 1)| / |n| fx fy), one
  // division.
  const vec3 pc = point_of(c);
  const vec3 du = chord(usable(xf, d, tol), usable(xb, d, tol), point_of(xf), point_of(xb), pc, ok_u);
  const vec3 dv = chord(usable(yf, d, tol), usable(yb, d, tol), point_of(yf), point_of(yb), pc, ok_v);
  const vec3 n = cross(du, dv);
  const float len = length(n);
  const float nr = abs(dot(n, vec3(c.ray, 1.0)));
  float a = nan_value();
  if (ok_u && ok_v && len > 0.0 && nr > 0.0) {
    if (p.distorted == 0u) {
      a = d * d * len / (nr * p.fx * p.fy);
    } else {
      bool ok_ru, ok_rv;
      const vec2 ru = chord2(!isnan(xf.ray.x), !isnan(xb.ray.x), xf.ray, xb.ray, c.ray, inv_k, ok_ru);
      const vec2 rv = chord2(!isnan(yf.ray.x), !isnan(yb.ray.x), yf.ray, yb.ray, c.ray, inv_k, ok_rv);
      const float jac = ok_ru && ok_rv ? abs(ru.x * rv.y - ru.y * rv.x) : 0.0;
      if (jac > 0.0) a = d * d * jac * len / nr;
    }
  }
  return a;
}

// A lattice row of the block: its COLS = 4 columns (d, ray x, ray y as vec4s) and the column either side
// (left, right). Plain values, no arrays, so every access is a register (a driver may not unroll a loop
// over an array, and an array indexed in a loop is memory).
struct Row {
  vec4 d, rx, ry;
  Point left, right;
};

Row read_row(int x0, int y, int k) {
  const Point a = read_point(x0, y), b = read_point(x0 + k, y), c = read_point(x0 + 2 * k, y),
              e = read_point(x0 + 3 * k, y);
  return Row(vec4(a.d, b.d, c.d, e.d), vec4(a.ray.x, b.ray.x, c.ray.x, e.ray.x), vec4(a.ray.y, b.ray.y, c.ray.y, e.ray.y),
             read_point(x0 - k, y), read_point(x0 + 4 * k, y));
}

// Column c of a row: -1 and 4 are the columns either side.
Point column(Row r, int c) {
  if (c < 0) return r.left;
  if (c > 3) return r.right;
  return Point(r.d[c], vec2(r.rx[c], r.ry[c]));
}

void write_pixel(int x, int y, Row above, Row row, Row below, int c, float inv_k) {
  if (x >= int(p.width)) return;
  const uint i = uint(y) * p.width + uint(x);
  const Point centre = column(row, c);
  const bool valid = centre.d > 0.0 && !isnan(centre.ray.x);
  const float a = footprint(centre, column(row, c + 1), column(row, c - 1), column(below, c), column(above, c), inv_k);
  sx[i] = valid ? centre.d / p.fx : nan_value();
  sy[i] = valid ? centre.d / p.fy : nan_value();
  area[i] = valid ? a : nan_value();
}

void main_lattice() {
  const uint t = (gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  const uint k = max(p.step, 1u);
  const uint lattice_cols = (p.width + k - 1u) / k, lattice_rows = (p.height + k - 1u) / k;
  const uint blocks_x = (lattice_cols + COLS - 1u) / COLS, blocks_y = (lattice_rows + ROWS - 1u) / ROWS;
  if (t >= k * k * blocks_x * blocks_y) return;
  // Once per thread: its phase in x (fastest), block, phase in y: the next threads after a block take the blocks
  // below it in the same phases, so the rows two blocks share are read again from the cache (as in the quad walk).
  const uint phase_x = t % k, block = (t / k) % (blocks_x * blocks_y), phase_y = t / (k * blocks_x * blocks_y);
  const int x0 = int(phase_x + (block % blocks_x) * COLS * k);  // pixel column of the block's first lattice column
  const int y0 = int(phase_y + (block / blocks_x) * ROWS * k);
  const int ki = int(k);
  const float inv_k = 1.0 / float(k);

  Row above = read_row(x0, y0 - ki, ki), row = read_row(x0, y0, ki);
  for (uint r = 0u; r < ROWS; ++r) {
    const int y = y0 + int(r) * ki;
    if (y >= int(p.height)) break;
    const Row below = read_row(x0, y + ki, ki);
    write_pixel(x0, y, above, row, below, 0, inv_k);
    write_pixel(x0 + ki, y, above, row, below, 1, inv_k);
    write_pixel(x0 + 2 * ki, y, above, row, below, 2, inv_k);
    write_pixel(x0 + 3 * ki, y, above, row, below, 3, inv_k);
    above = row;
    row = below;
  }
}

// The quad walk, where rows and the step are multiples of 4 pixels (every real camera, and the pipeline's
// step, scale::areaStep): the lattice walk above with quads (four pixels side by side) for pixels. The quads
// step / 4 apart form lattices that need nothing from one another; each thread takes a block of one,
// SM_QUAD_COLS quad columns by p.quad_rows rows, and walks it row by row holding the quads above, the row's
// with a quad either side, and the quads below. Every load and store is a whole vec4 (lavapipe pays per load
// and store instruction, not per byte): per quad about 1.5 + 2 / p.quad_rows quad reads of three vec4
// loads each, and three stores. Consecutive threads take consecutive phases, so a subgroup reads consecutive
// quads where step / 4 >= its size.
struct Quad {
  vec4 d, rx, ry;
};

// The quad at quad column qx of row y; d = 0 and NaN rays outside the image (the load always in bounds).
Quad read_quad(int qx, int y) {
  const int quads_per_row = int(p.width) / 4;
  const bool inside = qx >= 0 && y >= 0 && qx < quads_per_row && y < int(p.height);
  const uint q = inside ? uint(y * quads_per_row + qx) : 0u;
  const vec4 d = depth_quads[q], r01 = ray_quads[2u * q], r23 = ray_quads[2u * q + 1u];
  const vec4 nan4 = vec4(nan_value());
  return Quad(inside ? d : vec4(0.0), inside ? vec4(r01.x, r01.z, r23.x, r23.z) : nan4,
              inside ? vec4(r01.y, r01.w, r23.y, r23.w) : nan4);
}

Point quad_point(Quad q, int j) { return Point(q.d[j], vec2(q.rx[j], q.ry[j])); }

float quad_footprint(Quad above, Quad row, Quad below, Quad right, Quad left, int j, float inv_k) {
  return footprint(quad_point(row, j), quad_point(right, j), quad_point(left, j), quad_point(below, j),
                   quad_point(above, j), inv_k);
}

void write_quad(int qx, int y, Quad above, Quad row, Quad below, Quad right, Quad left, float inv_k) {
  if (qx >= int(p.width / 4u)) return;
  const vec4 a = vec4(quad_footprint(above, row, below, right, left, 0, inv_k),
                      quad_footprint(above, row, below, right, left, 1, inv_k),
                      quad_footprint(above, row, below, right, left, 2, inv_k),
                      quad_footprint(above, row, below, right, left, 3, inv_k));
  const bvec4 valid = equal(uvec4(greaterThan(row.d, vec4(0.0))) & uvec4(not(isnan(row.rx))), uvec4(1u));
  const uint q = uint(y) * (p.width / 4u) + uint(qx);
  const vec4 nan4 = vec4(nan_value());
  sx_quads[q] = mix(nan4, row.d / p.fx, valid);
  sy_quads[q] = mix(nan4, row.d / p.fy, valid);
  area_quads[q] = mix(nan4, a, valid);
}

// A row of a block's SM_QUAD_COLS = 4 quad columns, as plain values: an array in a loop the driver does not
// unroll would be memory (the Row above says the same of the lattice walk).
shared float quad_cols_must_be_4[SM_QUAD_COLS == 4u ? 1 : -1];
struct QuadRow {
  Quad c0, c1, c2, c3;
};

QuadRow read_quad_row(int q0, int y, int kq) {
  return QuadRow(read_quad(q0, y), read_quad(q0 + kq, y), read_quad(q0 + 2 * kq, y), read_quad(q0 + 3 * kq, y));
}

void main_quads() {
  const uint t = (gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  const uint k = max(p.step, 4u), kq = k / 4u, rows = max(p.quad_rows, 1u);
  const uint quads_per_row = p.width / 4u;
  const uint blocks_x = ((quads_per_row + kq - 1u) / kq + SM_QUAD_COLS - 1u) / SM_QUAD_COLS;
  const uint blocks_y = ((p.height + k - 1u) / k + rows - 1u) / rows;
  if (t >= kq * k * blocks_x * blocks_y) return;
  // Once per thread: its phase in quads along the row (fastest), block along the row, block in y, phase in y.
  // A work group's threads read a few long runs of their rows, and the next groups take the blocks below
  // them in the same phase: the rows two blocks share (one's last two, the next one's first two) are read
  // again while they are still in the cache. With the phase in y before the block in y, that second read
  // came a ninth of the image later, from memory (README, Benchmark: what changed the kernels).
  const uint phase_q = t % kq, rest = t / kq;
  const uint bx = rest % blocks_x, rest2 = rest / blocks_x;
  const uint by = rest2 % blocks_y, phase_y = rest2 / blocks_y;
  const int q0 = int(phase_q + bx * SM_QUAD_COLS * kq);  // quad column of the block's first lattice column
  const int y0 = int(phase_y + by * rows * k);
  const int ki = int(k), kqi = int(kq);
  const float inv_k = 1.0 / float(k);
  QuadRow above = read_quad_row(q0, y0 - ki, kqi), row = read_quad_row(q0, y0, kqi);
  for (uint r = 0u; r < rows; ++r) {
    const int y = y0 + int(r) * ki;
    if (y >= int(p.height)) break;
    const QuadRow below = read_quad_row(q0, y + ki, kqi);
    const Quad left = read_quad(q0 - kqi, y), right = read_quad(q0 + 4 * kqi, y);
    write_quad(q0, y, above.c0, row.c0, below.c0, row.c1, left, inv_k);
    write_quad(q0 + kqi, y, above.c1, row.c1, below.c1, row.c2, row.c0, inv_k);
    write_quad(q0 + 2 * kqi, y, above.c2, row.c2, below.c2, row.c3, row.c1, inv_k);
    write_quad(q0 + 3 * kqi, y, above.c3, row.c3, below.c3, right, row.c2, inv_k);
    above = row;
    row = below;
  }
}

void main() {
  if (p.quads != 0u)
    main_quads();
  else
    main_lattice();
}
