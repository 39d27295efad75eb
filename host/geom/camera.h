// Pinhole camera with OpenCV distortion (k1 k2 p1 p2 k3 [k4 k5 k6], rational model when k4..k6 are set).
// Pixels follow the OpenCV convention: pixel centres at integer coordinates, (0,0) the centre of the
// top-left pixel. Camera frame: x right, y down, z forward (mm).
#pragma once
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

namespace dm::geom {

struct Camera {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  std::array<double, 8> dist{};  // k1 k2 p1 p2 k3 k4 k5 k6

  // Normalized (x/z, y/z) -> distorted normalized coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  // Distorted normalized -> undistorted normalized, by fixed-point iteration refined with Newton steps.
  // nullopt when it does not converge (far outside the calibrated field of view).
  std::optional<Eigen::Vector2d> undistort(const Eigen::Vector2d& xd) const;

  // Camera-frame point -> pixel; nullopt when z <= 0.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& pc) const;
  // Pixel -> unit-depth ray (x, y, 1) in the camera frame.
  std::optional<Eigen::Vector3d> unproject(const Eigen::Vector2d& px) const;

  bool hasDistortion() const;
  // The largest normalized radius² (x/z)² + (y/z)² up to which the radial model maps radii monotonically
  // (r * radial(r) increasing), at most 400 (87 degrees off axis). Beyond it the polynomial folds back, and a
  // point far outside the field of view would project inside the image: projections there are not images.
  double maxRadius2() const;
  bool inside(const Eigen::Vector2d& px, double margin = 0) const {
    return px.x() >= -0.5 + margin && px.y() >= -0.5 + margin && px.x() < width - 0.5 - margin &&
           px.y() < height - 0.5 - margin;
  }
  // The same camera for an image scaled by `s` (e.g. 0.5 for half resolution), pixel centres kept consistent.
  Camera scaled(double s) const;
  // Builds fx, fy, cx, cy from a field of view in degrees (principal point at the image centre).
  static Camera fromFov(int width, int height, double hfovDeg, double vfovDeg);
  // Throws std::invalid_argument naming `what` when a field is out of range.
  void check(const std::string& what) const;
  // "" when the lens model maps the image plausibly; else what is wrong: an image corner or edge that does not
  // undistort, lies beyond the monotonic radius, or whose ray is more than 4x or less than 0.4x as far off axis
  // as the pinhole would put it (real lenses, fisheyes included, stay well inside that).
  std::string implausibility() const;
};

}  // namespace dm::geom
