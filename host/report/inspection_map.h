// Paper 000's 2D inspection map: the structure's surfaces found in the point cloud (RANSAC planes), each
// unfolded onto its own plane (horizontal axis level, vertical axis up), laid side by side; defect points
// drawn in their class colour with their ids, a scale bar and a legend. Written as PNG and SVG. Each surface is
// named by orientation and position (surface_names.h); in the SVG each defect is one group
// (<g class="defect" data-id=.. data-class=..>) holding its outline and its label, labels placed clear of one
// another (with a leader line when moved from the defect), everything clipped to its panel.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "quantify/defect_record.h"

namespace dm::report {

struct MapPlane {
  Eigen::Vector3d origin, u, v, normal;  // u level, v up the plane (or along the view for floors)
  double u0 = 0, u1 = 0, v0 = 0, v1 = 0; // extent of its points (mm)
  std::size_t points = 0;
};

struct PlaneSegmentation {
  std::vector<MapPlane> planes;
  std::vector<int> planeOf;  // per point: plane index or -1
  Eigen::Vector3d up = Eigen::Vector3d(0, -1, 0);  // the world's up the planes were levelled by
};

// `up`: the world's up direction (e.g. the mean of the cameras' -y axes). Deterministic.
PlaneSegmentation segmentPlanes(const std::vector<Eigen::Vector3f>& points, const Eigen::Vector3d& up,
                                double thresholdMm = 10, int maxPlanes = 10);

struct MapInput {
  const std::vector<Eigen::Vector3f>* points = nullptr;
  const std::vector<std::array<std::uint8_t, 3>>* rgb = nullptr;
  const std::vector<int>* instanceOf = nullptr;  // per point: defect id or -1
  const std::vector<quantify::DefectRecord>* defects = nullptr;
  double voxelMm = 2.5;
  int pixelsPerMetre = 400;
  // Where the cameras were (their mean centre): the side each surface is named from (surface_names.h).
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Constant(NAN);
};

// Writes both files atomically; returns the PNG's size.
std::pair<int, int> writeInspectionMap(const MapInput& in, const PlaneSegmentation& seg,
                                       const std::filesystem::path& png, const std::filesystem::path& svg);

}  // namespace dm::report
