// points.las: the labelled cloud for survey tools (CloudCompare, PDAL, QGIS), written to the ASPRS LAS 1.4
// specification (R15), point data record format 7 (x y z, RGB, 256 classes) with one extra-bytes dimension:
//   coordinates in metres in the run's world frame, scale 0.1 mm; the frame is declared by an OGC WKT VLR as a
//     local engineering CRS (the data is not georeferenced);
//   classification: 1 (unclassified) for points of no defect, 64 + class id for defect points (64 crack,
//     65 detachment, ..., 72 efflorescence: 64-255 is the user-definable range), named in a classification
//     lookup VLR;
//   user data: the class id + 1 (0: none), a copy that survives tools which remap classifications;
//   extra bytes "defect_id" (int32, described in an extra-bytes VLR, no-data -1): the defect's id in defects.json;
//   return 1 of 1, point source ID 0, GPS time 0 (the points are fused from many frames); RGB scaled to 16 bits.
#pragma once
#include <filesystem>

#include "report/ply.h"

namespace dm::report {

inline constexpr int kLasUnclassified = 1;
inline constexpr int kLasDefectClassBase = 64;
inline constexpr int kLasHeaderSize = 375;
inline constexpr int kLasRecordSize = 40;  // format 7 (36 bytes) + defect_id (4)

void writeLas(const std::filesystem::path& path, const LabelledCloud& cloud);

}  // namespace dm::report
