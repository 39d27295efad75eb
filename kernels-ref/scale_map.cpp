#include "scale_map.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dm::ref {

ScaleMaps scaleMap(const iface::ScaleMapParams& p, std::span<const float> depth, std::span<const iface::vec2> rays) {
  const std::size_t n = static_cast<std::size_t>(p.width) * p.height;
  if (depth.size() != n || rays.size() != n)
    throw std::invalid_argument("scale_map: depth has " + std::to_string(depth.size()) + " and rays " +
                                std::to_string(rays.size()) + " values, expected " + std::to_string(n));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  ScaleMaps m{std::vector<float>(n, nan), std::vector<float>(n, nan), std::vector<float>(n, nan)};
  const int W = static_cast<int>(p.width), H = static_cast<int>(p.height);
  auto at = [&](int x, int y) { return static_cast<std::size_t>(y) * p.width + x; };
  auto usable = [&](int x, int y, float d) {
    if (x < 0 || y < 0 || x >= W || y >= H) return false;
    const float dn = depth[at(x, y)];
    return dn > 0.0f && std::abs(dn - d) <= p.edge_abs_mm + p.edge_rel * d;
  };
  auto point = [&](int x, int y) {
    const std::size_t i = at(x, y);
    return Eigen::Vector3d(depth[i] * double(rays[i].x), depth[i] * double(rays[i].y), depth[i]);
  };
  // Derivative of value() along (sx, sy) at (x, y) by central difference, or one-sided where only one side is
  // usable(); false when neither is. Used for the surface (back-projected points) and for the ray map.
  auto difference = [&](auto usableAt, auto value, int x, int y, int sx, int sy, auto& out) {
    const bool fwd = usableAt(x + sx, y + sy), back = usableAt(x - sx, y - sy);
    const double k = std::max(std::abs(sx), std::abs(sy));
    if (fwd && back)
      out = (value(x + sx, y + sy) - value(x - sx, y - sy)) / (2 * k);
    else if (fwd)
      out = (value(x + sx, y + sy) - value(x, y)) / k;
    else if (back)
      out = (value(x, y) - value(x - sx, y - sy)) / k;
    else
      return false;
    return true;
  };
  auto hasRay = [&](int x, int y) { return x >= 0 && y >= 0 && x < W && y < H && !std::isnan(rays[at(x, y)].x); };
  auto ray = [&](int x, int y) { return Eigen::Vector2d(rays[at(x, y)].x, rays[at(x, y)].y); };
  auto derivative = [&](int x, int y, int sx, int sy, float d, Eigen::Vector3d& dp) {
    return difference([&](int u, int v) { return usable(u, v, d); }, point, x, y, sx, sy, dp);
  };
  auto rayDerivative = [&](int x, int y, int sx, int sy, Eigen::Vector2d& dr) {
    return difference(hasRay, ray, x, y, sx, sy, dr);
  };
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const std::size_t i = at(x, y);
      const float d = depth[i];
      if (!(d > 0.0f) || std::isnan(rays[i].x)) continue;
      m.sx[i] = d / p.fx;
      m.sy[i] = d / p.fy;
      Eigen::Vector3d du, dv;
      const int k = static_cast<int>(std::max(p.step, 1u));
      if (derivative(x, y, k, 0, d, du) && derivative(x, y, 0, k, d, dv)) {
        const Eigen::Vector3d n = du.cross(dv);
        const double cosr = n.norm() > 0 ? std::abs(n.dot(Eigen::Vector3d(rays[i].x, rays[i].y, 1))) / n.norm() : 0;
        if (!(cosr > 0)) continue;
        if (p.distorted == 0) {
          m.area[i] = static_cast<float>(double(d) * d / (cosr * p.fx * p.fy));
        } else {
          Eigen::Vector2d ru, rv;
          const double jac = rayDerivative(x, y, k, 0, ru) && rayDerivative(x, y, 0, k, rv)
                                 ? std::abs(ru.x() * rv.y() - ru.y() * rv.x())
                                 : 0;
          if (jac > 0) m.area[i] = static_cast<float>(double(d) * d * jac / cosr);
        }
      }
    }
  return m;
}

}  // namespace dm::ref
