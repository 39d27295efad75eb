// The smallest defect worth reporting, in physical units so that it does not depend on the camera, the distance
// or the number of views: a crack shorter than a few centimetres or an area smaller than a few square
// centimetres is what a bridge inspection does not record (and what the voting leaves of a detector's specks).
// Sizes are taken from the points: a crack's extent along its main axis, an area's points on the voxel grid of
// its own plane.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "instances.h"

namespace dm::cluster {

struct MinSize {
  double crackLengthMm = 30;  // along the crack's main axis
  double areaMm2 = 200;       // about 14 x 14 mm
  void check() const;         // throws std::invalid_argument naming the option (config names)
};

// The area an instance's points cover on its own plane (axes 1 and 2), for points `voxelMm` apart (plane_raster.h).
double coveredAreaMm2(const std::vector<Eigen::Vector3f>& points, const Instance& instance, double voxelMm);

// Leaves out the instances below the minimum (their points become unclustered: class kept, no instance) and
// renumbers the rest in order; returns how many were left out.
int dropBelowMinSize(ClusterResult& result, const std::vector<Eigen::Vector3f>& points, double voxelMm,
                     const MinSize& minimum);

}  // namespace dm::cluster
