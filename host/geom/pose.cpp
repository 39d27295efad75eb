#include "pose.h"

#include <stdexcept>

namespace dm::geom {

Pose lookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& forward, const Eigen::Vector3d& up) {
  const Eigen::Vector3d f = forward.normalized();
  Eigen::Vector3d r = f.cross(up);
  if (r.norm() < 1e-9) throw std::invalid_argument("lookAt: forward is parallel to up");
  r.normalize();
  const Eigen::Vector3d d = f.cross(r);  // image down
  Eigen::Matrix3d camToWorld;
  camToWorld.col(0) = r;
  camToWorld.col(1) = d;
  camToWorld.col(2) = f;
  Pose p;
  p.R = camToWorld.transpose();
  p.t = -p.R * center;
  return p;
}

}  // namespace dm::geom
