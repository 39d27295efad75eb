#include "transfer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace dm {

std::string TransferCurve::name() const {
  if (kind == Linear) return "linear";
  if (kind == Srgb) return "srgb";
  char b[32];
  std::snprintf(b, sizeof b, "gamma:%.3f", gamma);
  return b;
}

double TransferCurve::encode(double x) const {
  x = std::clamp(x, 0.0, 1.0);
  switch (kind) {
    case Linear: return x;
    case Srgb: return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1 / 2.4) - 0.055;
    default: return std::pow(x, 1 / gamma);
  }
}

double TransferCurve::decode(double v) const {
  v = std::clamp(v, 0.0, 1.0);
  switch (kind) {
    case Linear: return v;
    case Srgb: return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
    default: return std::pow(v, gamma);
  }
}

std::array<float, 256> TransferCurve::decodeTable() const {
  std::array<float, 256> t{};
  for (int v = 0; v < 256; ++v) t[v] = static_cast<float>(decode(v / 255.0));
  return t;
}

TransferCurve TransferCurve::parse(const std::string& t) {
  if (t == "linear") return {Linear, 1};
  if (t == "srgb") return {Srgb, 2.2};
  if (t.rfind("gamma:", 0) == 0) {
    std::size_t used = 0;
    double g = 0;
    try {
      g = std::stod(t.substr(6), &used);
    } catch (...) {
      used = 0;
    }
    if (used > 0 && used == t.size() - 6 && g >= 1 && g <= 4) return {Gamma, g};
  }
  throw std::invalid_argument("transfer curve '" + t + "': expected linear, srgb or gamma:G with 1 <= G <= 4");
}

}  // namespace dm
