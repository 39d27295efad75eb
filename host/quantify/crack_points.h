// A crack's length from its 3D points, independent of any one view (a long crack rarely fits whole in an
// image): the points projected onto their best-fit plane, rasterized at half the point spacing, closed,
// skeletonized (skeleton.h) and the chains' smoothed lengths summed, in mm.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace dm::quantify {

struct PointsLength {
  double length = 0;     // along the skeleton (mm)
  double endToEnd = 0;   // between the farthest free ends (mm)
  double cellMm = 0;     // raster cell used
};

PointsLength crackLengthFromPoints(const std::vector<Eigen::Vector3f>& points, double spacingMm);

}  // namespace dm::quantify
