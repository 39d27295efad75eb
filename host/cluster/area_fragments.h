// An area defect reported twice: the vote keeps a point where half the views that see it detected it, so across a
// large defect it leaves gaps (at a seam of the views, where few of them agree), and DBSCAN makes a piece beyond a
// gap an instance of its own, a "spalling" inside or at the edge of a spalling. A much smaller instance of an area
// class (kFragmentSizeRatio) whose points lie mostly (kFragmentInsideShare) within kFragmentGapMm of a larger one
// of its class on the same plane (the larger's points on its plane raster, grown by the gap, holes filled) is that
// defect's fragment, and joins it.
#pragma once
#include <Eigen/Core>
#include <vector>

#include "instances.h"

namespace dm::cluster {

constexpr double kFragmentGapMm = 30;       // how far beyond a defect's points a fragment of it may lie
constexpr double kFragmentInsideShare = 0.5;  // a fragment's points within the gap of the larger's, at least
constexpr double kFragmentSizeRatio = 10;   // the larger holds at least this many times the fragment's points

// The instances with each area fragment joined to the defect it lies on (cluster::joinInstances), in the order of
// class and smallest point; `joined`, when given, counts the fragments. `voxelMm`: the points' spacing.
ClusterResult joinAreaFragments(const ClusterResult& clusters, const std::vector<Eigen::Vector3f>& points, double voxelMm,
                                int* joined = nullptr);

}  // namespace dm::cluster
