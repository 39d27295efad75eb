// points.las: the labelled cloud for survey tools (CloudCompare, PDAL, QGIS), written to the ASPRS LAS 1.2
// specification, point data record format 2 (x y z, RGB), which every LAS reader takes:
//   coordinates in metres (the run's world frame, no CRS: the data is not georeferenced), scale 0.1 mm;
//   classification: 1 (unclassified) for points of no defect, 13 + class id for defect points (13 crack,
//     14 detachment, ..., 21 efflorescence; ASPRS has no codes for concrete defects, and 13-31 are the codes
//     format 2 leaves undefined);
//   user data: the class id + 1 (0: none), as a copy that survives tools which remap classifications;
//   point source ID: the defect (instance) id + 1 (0: none); return 1 of 1; RGB scaled to 16 bits.
#pragma once
#include <filesystem>

#include "report/ply.h"

namespace dm::report {

inline constexpr int kLasUnclassified = 1;
inline constexpr int kLasDefectClassBase = 13;

void writeLas(const std::filesystem::path& path, const LabelledCloud& cloud);

}  // namespace dm::report
