// Metric scale of an SfM model from depth: for every tracked observation with valid sensor depth (aligned to
// the RGB image), the ratio of the sensor's depth to the point's depth in that camera. The scale is their
// median; the spread is reported as the MAD, with the count, in run.json.
#pragma once
#include <cstddef>
#include <vector>

namespace dm::sfm {

struct ScaleEstimate {
  double scale = 1;       // model units -> mm
  double mad = 0;         // median absolute deviation of the ratios
  std::size_t count = 0;  // observations used
  double relativeSpread() const { return scale > 0 ? 1.4826 * mad / scale : 0; }
};

// Ratios sensor depth / model depth; non-finite and non-positive ones are ignored. Throws
// std::runtime_error when fewer than `minCount` remain.
ScaleEstimate robustScale(std::vector<double> ratios, std::size_t minCount = 20);

}  // namespace dm::sfm
