// A defect's points laid on its own plane as a raster of cells twice the point spacing (so that a cell inside
// the defect holds a point however the plane is tilted against the voxel grid the points came from), with the
// number of points per cell. The interior's mean count is the points' density, and the area is the points over
// it: unbiased at the outline (a cell there holds as many points as it is covered) and at any tilt; the outline
// (cells at least half full, closed by one cell) is concave where the defect is. The minimum size measures an
// area on it, the IFC body of an area defect is drawn from it, and an area defect that every view cuts is
// measured on it.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace dm::cluster {

struct PlaneRaster {
  cv::Mat counts;         // CV_32S, points per cell
  double u0 = 0, v0 = 0;  // the plane coordinates (mm, from the origin along u and v) of cell (0, 0)'s corner
  double cell = 0;        // cell edge (mm)
  double full = 1;        // the points a cell inside the defect holds (the mean over cells with all 8 neighbours set)
  double points = 0;      // the points laid
  double area() const;    // mm²: points / full x the cell's area
  cv::Mat covered() const;  // CV_8U, 255 where a cell is at least half full, closed by one cell
};

// `indices`: the points to lay (all when null). `spacingMm`: the point spacing (cells are twice it; coarser when
// the raster would pass 64 M cells).
PlaneRaster planeRaster(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>* indices,
                        const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double spacingMm);

}  // namespace dm::cluster
