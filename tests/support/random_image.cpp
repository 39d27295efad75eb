#include "random_image.h"

#include <cmath>
#include <limits>

namespace dm::test {

RandomAreaImage randomAreaImage(std::uint32_t width, std::uint32_t height, std::uint32_t seed, double holeRate,
                                double classRate, int labelCount) {
  RandomAreaImage im;
  im.width = width;
  im.height = height;
  const std::size_t n = static_cast<std::size_t>(width) * height;
  im.map.resize(n);
  im.raster.resize(n);
  im.labels.resize(n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  // Areas from 1e-4 to ~1 mm² per pixel (a 4K camera at 0.3 m to a depth camera at 3 m).
  std::uniform_real_distribution<float> logArea(-4.0f, 0.0f);
  const float holes[3] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                          -std::numeric_limits<float>::infinity()};
  for (std::size_t i = 0; i < n; ++i) {
    im.map[i] = u(rng) < holeRate ? holes[rng() % 3] : std::pow(10.0f, logArea(rng));
    std::uint16_t bits = 0;
    if (u(rng) < classRate) {
      bits = static_cast<std::uint16_t>(1u << (rng() % 9));
      if (u(rng) < 0.1) bits |= static_cast<std::uint16_t>(1u << (rng() % 9));  // overlapping masks
    }
    im.raster[i] = bits;
    im.labels[i] = static_cast<std::int32_t>(rng() % static_cast<std::uint32_t>(labelCount));
  }
  return im;
}

}  // namespace dm::test
