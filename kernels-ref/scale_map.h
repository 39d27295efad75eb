// Reference twin of scale_map (shaders/iface/scale_map.h), accumulating in double.
#pragma once
#include <span>
#include <vector>

#include "iface/scale_map.h"

namespace dm::ref {

struct ScaleMaps {
  std::vector<float> sx, sy, area;  // NaN where invalid
};

ScaleMaps scaleMap(const iface::ScaleMapParams& p, std::span<const float> depth, std::span<const iface::vec2> rays);

}  // namespace dm::ref
