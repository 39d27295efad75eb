// Seeded, awkward inputs shared by the kernel tests: maps with NaN/inf holes, sparse class rasters.
#pragma once
#include <cstdint>
#include <random>
#include <vector>

namespace dm::test {

struct RandomAreaImage {
  std::uint32_t width = 0, height = 0;
  std::vector<float> map;
  std::vector<std::uint16_t> raster;
  std::vector<std::int32_t> labels;
};

// `holeRate`: fraction of map values replaced by NaN, +inf or -inf; `classRate`: fraction of pixels with a
// class bit; labels in [0, labelCount).
RandomAreaImage randomAreaImage(std::uint32_t width, std::uint32_t height, std::uint32_t seed, double holeRate,
                                double classRate, int labelCount);

}  // namespace dm::test
