// points.ply: binary little-endian PLY with x y z (float, mm), red green blue (uchar), class and instance
// (int, -1 = none). CloudCompare shows class and instance as scalar fields; MeshLab shows the colours.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace dm::report {

struct LabelledCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<std::uint8_t, 3>> rgb;
  std::vector<int> cls, instance;
};

void writePly(const std::filesystem::path& path, const LabelledCloud& cloud);
// Reads what writePly writes; throws io::FormatError naming the file and the problem.
LabelledCloud readPly(const std::filesystem::path& path);

}  // namespace dm::report
