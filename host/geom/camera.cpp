#include "camera.h"

#include <cstdio>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

namespace dm::geom {

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const auto& d = dist;
  const double radial = (1 + d[0] * r2 + d[1] * r4 + d[4] * r6) / (1 + d[5] * r2 + d[6] * r4 + d[7] * r6);
  return {x * radial + 2 * d[2] * x * y + d[3] * (r2 + 2 * x * x),
          y * radial + d[2] * (r2 + 2 * y * y) + 2 * d[3] * x * y};
}

std::optional<Eigen::Vector2d> Camera::undistort(const Eigen::Vector2d& xd) const {
  if (!hasDistortion()) return xd;
  // Fixed point x = (xd - tangential(x)) / radial(x), then Newton on distort(x) = xd with a numeric
  // Jacobian for the last digits (the fixed point converges slowly where distortion is strong).
  Eigen::Vector2d x = xd;
  for (int i = 0; i < 20; ++i) {
    const double r2 = x.squaredNorm(), r4 = r2 * r2, r6 = r4 * r2;
    const auto& d = dist;
    const double radial = (1 + d[0] * r2 + d[1] * r4 + d[4] * r6) / (1 + d[5] * r2 + d[6] * r4 + d[7] * r6);
    const Eigen::Vector2d tang(2 * d[2] * x.x() * x.y() + d[3] * (r2 + 2 * x.x() * x.x()),
                               d[2] * (r2 + 2 * x.y() * x.y()) + 2 * d[3] * x.x() * x.y());
    if (std::abs(radial) < 1e-6) return std::nullopt;
    x = (xd - tang) / radial;
  }
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector2d f = distort(x) - xd;
    if (f.norm() < 1e-14) break;
    const double h = 1e-7;
    Eigen::Matrix2d J;
    J.col(0) = (distort(x + Eigen::Vector2d(h, 0)) - distort(x - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(x + Eigen::Vector2d(0, h)) - distort(x - Eigen::Vector2d(0, h))) / (2 * h);
    if (std::abs(J.determinant()) < 1e-12) return std::nullopt;
    x -= J.inverse() * f;
  }
  if (!x.allFinite() || (distort(x) - xd).norm() > 1e-9) return std::nullopt;
  return x;
}

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& pc) const {
  if (pc.z() <= 0) return std::nullopt;
  const Eigen::Vector2d xd = distort(Eigen::Vector2d(pc.x() / pc.z(), pc.y() / pc.z()));
  return Eigen::Vector2d(fx * xd.x() + cx, fy * xd.y() + cy);
}

std::optional<Eigen::Vector3d> Camera::unproject(const Eigen::Vector2d& px) const {
  const auto xn = undistort(Eigen::Vector2d((px.x() - cx) / fx, (px.y() - cy) / fy));
  if (!xn) return std::nullopt;
  return Eigen::Vector3d(xn->x(), xn->y(), 1.0);
}

bool Camera::hasDistortion() const {
  for (double d : dist)
    if (d != 0) return true;
  return false;
}

double Camera::maxRadius2() const {
  const auto& d = dist;
  auto rho = [&](double r) {
    const double r2 = r * r, r4 = r2 * r2, r6 = r4 * r2;
    return r * (1 + d[0] * r2 + d[1] * r4 + d[4] * r6) / (1 + d[5] * r2 + d[6] * r4 + d[7] * r6);
  };
  constexpr double kMax = 20, kStep = 1.0 / 512;
  double prev = 0;
  for (double r = kStep; r <= kMax; r += kStep) {
    const double now = rho(r);
    if (!(now > prev)) return (r - kStep) * (r - kStep);
    prev = now;
  }
  return kMax * kMax;
}

Camera Camera::scaled(double s) const {
  Camera c = *this;
  c.width = static_cast<int>(std::lround(width * s));
  c.height = static_cast<int>(std::lround(height * s));
  c.fx = fx * s;
  c.fy = fy * s;
  // Pixel centres at integers: the corner (-0.5) maps to the corner.
  c.cx = (cx + 0.5) * s - 0.5;
  c.cy = (cy + 0.5) * s - 0.5;
  return c;
}

Camera Camera::fromFov(int width, int height, double hfovDeg, double vfovDeg) {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = 0.5 * width / std::tan(0.5 * hfovDeg * M_PI / 180.0);
  c.fy = 0.5 * height / std::tan(0.5 * vfovDeg * M_PI / 180.0);
  c.cx = 0.5 * width - 0.5;
  c.cy = 0.5 * height - 0.5;
  return c;
}

void Camera::check(const std::string& what) const {
  auto fail = [&](const std::string& m) { throw std::invalid_argument(what + ": " + m); };
  if (width <= 0 || height <= 0)
    fail("image size " + std::to_string(width) + "x" + std::to_string(height) + " is not positive");
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy))
    fail("focal lengths must be positive and finite");
  if (!std::isfinite(cx) || !std::isfinite(cy)) fail("principal point must be finite");
  for (double d : dist)
    if (!std::isfinite(d)) fail("distortion coefficients must be finite");
}

std::string Camera::implausibility() const {
  const double us[] = {-0.5, (width - 1) / 2.0, width - 0.5}, vs[] = {-0.5, (height - 1) / 2.0, height - 0.5};
  const double r2max = maxRadius2();
  for (double u : us)
    for (double v : vs) {
      const Eigen::Vector2d xd((u - cx) / fx, (v - cy) / fy);
      const double rd = xd.norm();
      if (rd < 1e-3) continue;
      char at[64];
      std::snprintf(at, sizeof at, "pixel (%.1f, %.1f)", u, v);
      const auto xu = undistort(xd);
      if (!xu) return std::string("the distortion does not invert at ") + at;
      if (xu->squaredNorm() > r2max) return std::string("the distortion folds back inside the image, at ") + at;
      const double ratio = xu->norm() / rd;
      if (ratio > 4 || ratio < 0.4) {
        char m[160];
        std::snprintf(m, sizeof m, "the distortion puts %s %.3gx as far off axis as a pinhole would", at, ratio);
        return m;
      }
    }
  return "";
}

}  // namespace dm::geom
