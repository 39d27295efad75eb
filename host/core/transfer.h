// A camera's transfer curve between linear radiance in [0, 1] and the 8-bit values it writes: linear, the sRGB
// curve (IEC 61966-2-1), or a pure power law. A dataset states it ("transfer" in dataset.json, sRGB when
// absent); measurements that integrate light (crack widths) invert it first.
#pragma once
#include <array>
#include <string>

namespace dm {

struct TransferCurve {
  enum Kind { Linear, Srgb, Gamma } kind = Srgb;
  double gamma = 2.2;                   // Gamma only: value = linear^(1/gamma)
  std::string name() const;             // "linear", "srgb", "gamma:2.070"
  double encode(double linear) const;   // [0, 1] -> [0, 1]
  double decode(double value) const;    // [0, 1] -> [0, 1]
  std::array<float, 256> decodeTable() const;  // 8-bit value -> linear
  // "linear", "srgb", "gamma:G" with 1 <= G <= 4; throws std::invalid_argument naming what is expected.
  static TransferCurve parse(const std::string& text);
};

}  // namespace dm
