// Rigid transforms. A camera pose is world->camera (R, t), as COLMAP stores it: p_cam = R * p_world + t.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dm::geom {

struct Pose {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return R * p + t; }
  Pose inverse() const { return {R.transpose(), -R.transpose() * t}; }
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.t + t}; }  // this after o
  Eigen::Vector3d center() const { return -R.transpose() * t; }           // camera centre in the world
};

// World->camera pose of a camera at `center` looking along `forward`, with `up` the world direction that
// should appear up in the image (OpenCV camera: x right, y down, z forward).
Pose lookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& forward, const Eigen::Vector3d& up);

}  // namespace dm::geom
