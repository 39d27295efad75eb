// Pixels of one view mapped onto the observed surface: each query fits a plane to the aligned depth around
// the pixel (least squares over the valid 3D points within a window) and intersects the pixel's ray with it,
// so lengths and widths are measured on the surface (tilt included) without the per-pixel depth noise.
#pragma once
#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "geom/camera.h"
#include "iface/common.h"

namespace dm::quantify {

struct LocalPlane {
  Eigen::Vector3d normal, point;  // camera frame (mm)
  double rms = 0;                 // residual of the fit (mm)
  int support = 0;                // points used
};

class SurfaceSampler {
 public:
  // `depth`: aligned depth (mm, 0 = none) of `camera`'s image size; `radiusPx`: half-width of the fit window;
  // `rays`: the camera's undistorted ray per pixel (scale::rayMap), computed here when empty.
  SurfaceSampler(const geom::Camera& camera, std::span<const float> depth, int radiusPx = 12,
                 std::span<const iface::vec2> rays = {});

  std::optional<LocalPlane> planeAt(const Eigen::Vector2d& px) const;
  // The surface point (camera frame) seen at pixel `px`, on the plane fitted around `around` (default: px).
  std::optional<Eigen::Vector3d> pointAt(const Eigen::Vector2d& px, const LocalPlane& plane) const;
  std::optional<Eigen::Vector3d> pointAt(const Eigen::Vector2d& px) const;
  // Depth (mm) the plane gives at px, for the noise model.
  const geom::Camera& camera() const { return camera_; }

 private:
  geom::Camera camera_;
  std::span<const float> depth_;
  int radius_;
  std::vector<iface::vec2> ownRays_;
  std::span<const iface::vec2> rays_;  // undistorted normalized ray per pixel (NaN: none)
};

}  // namespace dm::quantify
