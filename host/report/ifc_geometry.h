// The bodies defects.ifc gives its defects and their host, as triangle face sets (IfcTriangulatedFaceSet) in
// world millimetres:
//   an area defect: its points on their plane (the plane of its two main axes) as a raster
//     (cluster/plane_raster.h, for points `cellMm` apart: its cells at least half covered), each row's runs of
//     cells a quad: concave where the defect is, with its holes;
//   a crack: a ribbon of its width along its polyline: its points ordered along the main axis and averaged in
//     bins, so a bent crack bends;
//   the host: each surface plane of the inspection map (RANSAC planes) as the rectangle its points span.
#pragma once
#include <Eigen/Core>
#include <array>
#include <vector>

#include "quantify/defect_record.h"
#include "report/inspection_map.h"

namespace dm::report {

struct FaceSet {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;  // 0-based vertex indices
  double area() const;
};

FaceSet areaBody(const std::vector<Eigen::Vector3f>& points, const quantify::DefectRecord& d, double cellMm);
// `widthMm`: the ribbon's width (the crack's measured width; the caller chooses what to draw for one below
// the resolution). `binMm`: the polyline's step along the crack.
FaceSet crackBody(const std::vector<Eigen::Vector3f>& points, const quantify::DefectRecord& d, double widthMm,
                  double binMm = 10);
FaceSet hostBody(const PlaneSegmentation& planes);

}  // namespace dm::report
