#include "surface_sampler.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace dm::quantify {

SurfaceSampler::SurfaceSampler(const geom::Camera& camera, std::span<const float> depth, int radiusPx,
                               std::span<const iface::vec2> rays)
    : camera_(camera), depth_(depth), radius_(radiusPx) {
  const std::size_t n = std::size_t(camera.width) * camera.height;
  if (rays.size() == n) {
    rays_ = rays;
    return;
  }
  ownRays_.resize(n);
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const auto r = camera.unproject({double(x), double(y)});
      ownRays_[std::size_t(y) * camera.width + x] = r ? iface::vec2{float(r->x()), float(r->y())} : iface::vec2{NAN, NAN};
    }
  rays_ = ownRays_;
}

std::optional<LocalPlane> SurfaceSampler::planeAt(const Eigen::Vector2d& px) const {
  const int cx = static_cast<int>(std::lround(px.x())), cy = static_cast<int>(std::lround(px.y()));
  const int step = std::max(1, radius_ / 6);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int n = 0;
  std::vector<Eigen::Vector3d> pts;
  for (int y = cy - radius_; y <= cy + radius_; y += step) {
    if (y < 0 || y >= camera_.height) continue;
    for (int x = cx - radius_; x <= cx + radius_; x += step) {
      if (x < 0 || x >= camera_.width) continue;
      const std::size_t i = std::size_t(y) * camera_.width + x;
      const float d = depth_[i];
      const auto& r = rays_[i];
      if (!(d > 0) || !std::isfinite(r.x)) continue;
      const Eigen::Vector3d p(r.x * d, r.y * d, d);
      pts.push_back(p);
      sum += p;
      ++n;
    }
  }
  if (n < 12) return std::nullopt;
  const Eigen::Vector3d mean = sum / n;
  for (const auto& p : pts) outer += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(outer / n);
  LocalPlane pl;
  pl.normal = es.eigenvectors().col(0);
  if (pl.normal.dot(mean) > 0) pl.normal = -pl.normal;  // towards the camera
  pl.point = mean;
  pl.rms = std::sqrt(std::max(0.0, es.eigenvalues()[0]));
  pl.support = n;
  // A depth edge inside the window (two surfaces) makes a poor plane; the caller may use a smaller window.
  return pl;
}

std::optional<Eigen::Vector3d> SurfaceSampler::pointAt(const Eigen::Vector2d& px, const LocalPlane& plane) const {
  const auto r = camera_.unproject(px);
  if (!r) return std::nullopt;
  const double den = plane.normal.dot(*r);
  if (std::abs(den) < 1e-6) return std::nullopt;
  const double t = plane.normal.dot(plane.point) / den;
  if (!(t > 0)) return std::nullopt;
  return *r * t;
}

std::optional<Eigen::Vector3d> SurfaceSampler::pointAt(const Eigen::Vector2d& px) const {
  const auto pl = planeAt(px);
  if (!pl) return std::nullopt;
  return pointAt(px, *pl);
}

}  // namespace dm::quantify
