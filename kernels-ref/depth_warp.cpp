#include "depth_warp.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

#include "project_float.h"

namespace dm::ref {

using namespace dm::iface;

namespace {

struct I2 {
  int x, y;
};

std::array<std::uint32_t, 3> triangleVertices(std::uint32_t t, std::uint32_t w) {
  const std::uint32_t q = t >> 1u;
  const std::uint32_t p00 = (q / (w - 1u)) * w + q % (w - 1u);
  if ((t & 1u) == 0u) return {p00, p00 + 1u, p00 + w + 1u};
  return {p00, p00 + w + 1u, p00 + w};
}

I2 snap(const vec4& v) {
  return {static_cast<int>(std::floor(v.x * static_cast<float>(DW_SUBPIXEL) + 0.5f)),
          static_cast<int>(std::floor(v.y * static_cast<float>(DW_SUBPIXEL) + 0.5f))};
}

int edge(I2 a, I2 b, I2 p) { return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x); }
bool ownsEdge(I2 a, I2 b) { return (b.y - a.y) < 0 || ((b.y - a.y) == 0 && (b.x - a.x) > 0); }
bool covers(int w, I2 a, I2 b) { return w > 0 || (w == 0 && ownsEdge(a, b)); }
std::uint32_t floatBits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  return u;
}

// The triangle after the shader's accept tests, relative to its box, counter-clockwise; false if refused.
struct Tri {
  I2 a, b, c, lo, hi;
  std::uint32_t key;
};
bool setup(const DepthRasterParams& p, std::span<const vec4> verts, std::uint32_t t, Tri& tri) {
  const auto vi = triangleVertices(t, p.depth_width);
  const vec4 &v0 = verts[vi[0]], &v1 = verts[vi[1]], &v2 = verts[vi[2]];
  {
    if (v0.w == 0.0f || v1.w == 0.0f || v2.w == 0.0f) return false;
    const float zmin = std::min(v0.z, std::min(v1.z, v2.z)), zmax = std::max(v0.z, std::max(v1.z, v2.z));
    if (zmax - zmin > p.edge_abs_mm + p.edge_rel * zmin) return false;
    const float far =
        std::max({std::abs(v0.x), std::abs(v0.y), std::abs(v1.x), std::abs(v1.y), std::abs(v2.x), std::abs(v2.y)});
    if (far > DW_MAX_COORD) return false;
    tri.key = floatBits(zmin);
  }
  I2 a = snap(v0), b = snap(v1), c = snap(v2);
  tri.lo = {std::min({a.x, b.x, c.x}), std::min({a.y, b.y, c.y})};
  tri.hi = {std::max({a.x, b.x, c.x}), std::max({a.y, b.y, c.y})};
  if ((tri.hi.x - tri.lo.x > DW_MAX_TRIANGLE_PX * DW_SUBPIXEL ||
       tri.hi.y - tri.lo.y > DW_MAX_TRIANGLE_PX * DW_SUBPIXEL))
    return false;
  a = {a.x - tri.lo.x, a.y - tri.lo.y};
  b = {b.x - tri.lo.x, b.y - tri.lo.y};
  c = {c.x - tri.lo.x, c.y - tri.lo.y};
  const int area = edge(a, b, c);
  if (area == 0) return false;
  if (area < 0) std::swap(b, c);
  tri.a = a;
  tri.b = b;
  tri.c = c;
  return true;
}

}  // namespace

std::vector<vec4> depthProject(const DepthProjectParams& p, std::span<const std::uint16_t> depth,
                               std::span<const vec2> rays) {
  const std::size_t n = static_cast<std::size_t>(p.depth_width) * p.depth_height;
  if (depth.size() != n || rays.size() != n)
    throw std::invalid_argument("depth_warp: depth has " + std::to_string(depth.size()) + " and rays " +
                                std::to_string(rays.size()) + " values, expected " + std::to_string(n));
  std::vector<vec4> out(n, vec4{0, 0, 0, 0});
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint16_t d = depth[i];
    const vec2 ray = rays[i];
    if (d == 0 || std::isnan(ray.x) || std::isnan(ray.y)) continue;
    const float z = static_cast<float>(d) * p.t.w;
    const float pd[3] = {z * ray.x, z * ray.y, z};
    const float qx = p.r0.x * pd[0] + p.r0.y * pd[1] + p.r0.z * pd[2] + p.t.x;
    const float qy = p.r1.x * pd[0] + p.r1.y * pd[1] + p.r1.z * pd[2] + p.t.y;
    const float qz = p.r2.x * pd[0] + p.r2.y * pd[1] + p.r2.z * pd[2] + p.t.z;
    if (!(qz > 0.0f)) continue;
    float u, v;
    projectFloat(p.intr, p.dist0, p.dist1, qx, qy, qz, u, v);
    out[i] = vec4{u, v, qz, 1.0f};
  }
  return out;
}

DepthRasterResult depthRaster(const DepthRasterParams& p, std::span<const vec4> verts) {
  const std::size_t pixels = static_cast<std::size_t>(p.out_width) * p.out_height;
  if (verts.size() != static_cast<std::size_t>(p.depth_width) * p.depth_height)
    throw std::invalid_argument("depth_warp: " + std::to_string(verts.size()) + " vertices for a " +
                                std::to_string(p.depth_width) + "x" + std::to_string(p.depth_height) + " depth image");
  DepthRasterResult r;
  r.winner.assign(pixels, DW_NONE);
  r.depth.assign(pixels, 0.0f);
  if (p.depth_width < 2 || p.depth_height < 2) return r;
  std::vector<std::uint32_t> keys(pixels, DW_NONE);
  const std::uint32_t triangles = 2u * (p.depth_width - 1u) * (p.depth_height - 1u);
  for (int pass = 1; pass <= 2; ++pass) {
    for (std::uint32_t t = 0; t < triangles; ++t) {
      Tri tri;
      if (!setup(p, verts, t, tri)) continue;
      const int x0 = std::max(0, (tri.lo.x + DW_SUBPIXEL - 1) >> DW_SUBPIXEL_BITS);
      const int x1 = std::min(static_cast<int>(p.out_width) - 1, tri.hi.x >> DW_SUBPIXEL_BITS);
      const int y0 = std::max(0, (tri.lo.y + DW_SUBPIXEL - 1) >> DW_SUBPIXEL_BITS);
      const int y1 = std::min(static_cast<int>(p.out_height) - 1, tri.hi.y >> DW_SUBPIXEL_BITS);
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const I2 q{x * DW_SUBPIXEL - tri.lo.x, y * DW_SUBPIXEL - tri.lo.y};
          if (!covers(edge(tri.b, tri.c, q), tri.b, tri.c) || !covers(edge(tri.c, tri.a, q), tri.c, tri.a) ||
              !covers(edge(tri.a, tri.b, q), tri.a, tri.b))
            continue;
          const std::size_t px = static_cast<std::size_t>(y) * p.out_width + x;
          if (pass == 1)
            keys[px] = std::min(keys[px], tri.key);
          else if (keys[px] == tri.key)
            r.winner[px] = std::min(r.winner[px], t);
        }
    }
  }
  for (std::size_t px = 0; px < pixels; ++px) {
    if (r.winner[px] == DW_NONE) continue;
    const auto vi = triangleVertices(r.winner[px], p.depth_width);
    const vec4 &v0 = verts[vi[0]], &v1 = verts[vi[1]], &v2 = verts[vi[2]];
    const float bx = v1.x - v0.x, by = v1.y - v0.y, cx = v2.x - v0.x, cy = v2.y - v0.y;
    const float qx = static_cast<float>(px % p.out_width) - v0.x, qy = static_cast<float>(px / p.out_width) - v0.y;
    const float area = bx * cy - by * cx;
    const float wb = (qx * cy - qy * cx) / area, wc = (bx * qy - by * qx) / area;
    const float inv = (1.0f - wb - wc) / v0.z + wb / v1.z + wc / v2.z;
    r.depth[px] = 1.0f / inv;
  }
  return r;
}

}  // namespace dm::ref
