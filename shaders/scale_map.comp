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
// one is; `ok` false when neither is.
vec3 chord(bool use_f, bool use_b, vec3 f, vec3 b, vec3 c, float k, out bool ok) {
  ok = use_f || use_b;
  return ((use_f ? f : c) - (use_b ? b : c)) / (use_f && use_b ? 2.0 * k : k);
}
vec2 chord2(bool use_f, bool use_b, vec2 f, vec2 b, vec2 c, float k, out bool ok) {
  ok = use_f || use_b;
  return ((use_f ? f : c) - (use_b ? b : c)) / (use_f && use_b ? 2.0 * k : k);
}

bool usable(Point n, float d, float tol) { return n.d > 0.0 && abs(n.d - d) <= tol; }
vec3 point_of(Point n) { return n.d * vec3(n.ray, 1.0); }

// The tilt-aware footprint of centre c from its neighbours k pixels away along x (xf, xb) and y (yf, yb).
float footprint(Point c, Point xf, Point xb, Point yf, Point yb, float kf) {
  const float d = c.d;
  const float tol = p.edge_abs_mm + p.edge_rel * d;
  bool ok_u, ok_v;
  // The chords lie in the surface, so their cross product gives its normal without the finite-difference bias
  // of their lengths; the footprint on that tangent plane is d² / (|n . (x, y, 1)| fx fy).
  const vec3 pc = point_of(c);
  const vec3 du = chord(usable(xf, d, tol), usable(xb, d, tol), point_of(xf), point_of(xb), pc, kf, ok_u);
  const vec3 dv = chord(usable(yf, d, tol), usable(yb, d, tol), point_of(yf), point_of(yb), pc, kf, ok_v);
  const vec3 n = cross(du, dv);
  const float len = length(n);
  const float cosr = abs(dot(n, vec3(c.ray, 1.0))) / len;
  float a = nan_value();
  if (ok_u && ok_v && len > 0.0 && cosr > 0.0) {
    if (p.distorted == 0u) {
      a = d * d / (cosr * p.fx * p.fy);
    } else {
      bool ok_ru, ok_rv;
      const vec2 ru = chord2(!isnan(xf.ray.x), !isnan(xb.ray.x), xf.ray, xb.ray, c.ray, kf, ok_ru);
      const vec2 rv = chord2(!isnan(yf.ray.x), !isnan(yb.ray.x), yf.ray, yb.ray, c.ray, kf, ok_rv);
      const float jac = ok_ru && ok_rv ? abs(ru.x * rv.y - ru.y * rv.x) : 0.0;
      if (jac > 0.0) a = d * d * jac / cosr;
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

void write_pixel(int x, int y, Row above, Row row, Row below, int c, float kf) {
  if (x >= int(p.width)) return;
  const uint i = uint(y) * p.width + uint(x);
  const Point centre = column(row, c);
  const bool valid = centre.d > 0.0 && !isnan(centre.ray.x);
  const float a = footprint(centre, column(row, c + 1), column(row, c - 1), column(below, c), column(above, c), kf);
  sx[i] = valid ? centre.d / p.fx : nan_value();
  sy[i] = valid ? centre.d / p.fy : nan_value();
  area[i] = valid ? a : nan_value();
}

void main() {
  const uint t = (gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  const uint k = max(p.step, 1u);
  const uint lattice_cols = (p.width + k - 1u) / k, lattice_rows = (p.height + k - 1u) / k;
  const uint blocks_x = (lattice_cols + COLS - 1u) / COLS, blocks_y = (lattice_rows + ROWS - 1u) / ROWS;
  if (t >= k * k * blocks_x * blocks_y) return;
  // Once per thread: its phases and block (phase_x fastest).
  const uint phase_x = t % k, phase_y = (t / k) % k, block = t / (k * k);
  const int x0 = int(phase_x + (block % blocks_x) * COLS * k);  // pixel column of the block's first lattice column
  const int y0 = int(phase_y + (block / blocks_x) * ROWS * k);
  const int ki = int(k);
  const float kf = float(k);

  Row above = read_row(x0, y0 - ki, ki), row = read_row(x0, y0, ki);
  for (uint r = 0u; r < ROWS; ++r) {
    const int y = y0 + int(r) * ki;
    if (y >= int(p.height)) break;
    const Row below = read_row(x0, y + ki, ki);
    write_pixel(x0, y, above, row, below, 0, kf);
    write_pixel(x0 + ki, y, above, row, below, 1, kf);
    write_pixel(x0 + 2 * ki, y, above, row, below, 2, kf);
    write_pixel(x0 + 3 * ki, y, above, row, below, 3, kf);
    above = row;
    row = below;
  }
}
