#include "metric_scale.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace dm::sfm {

ScaleEstimate robustScale(std::vector<double> ratios, std::size_t minCount) {
  ratios.erase(std::remove_if(ratios.begin(), ratios.end(), [](double r) { return !(std::isfinite(r) && r > 0); }),
               ratios.end());
  if (ratios.size() < minCount)
    throw std::runtime_error("metric scale: only " + std::to_string(ratios.size()) +
                             " tracked observations have sensor depth (need " + std::to_string(minCount) + ")");
  auto median = [](std::vector<double>& v) {
    const auto mid = v.begin() + v.size() / 2;
    std::nth_element(v.begin(), mid, v.end());
    double m = *mid;
    if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
    return m;
  };
  ScaleEstimate e;
  e.count = ratios.size();
  e.scale = median(ratios);
  for (double& r : ratios) r = std::abs(r - e.scale);
  e.mad = median(ratios);
  return e;
}

}  // namespace dm::sfm
