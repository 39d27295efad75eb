// A JSON number as an int within bounds, for readers of user files: nlohmann's get<int>() of 1e30 is an
// undefined float-to-int cast (UBSan's float-cast-overflow), and of 2^40 a silent wrap.
#pragma once
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>

namespace dm::io {

// `v` as an int in [lo, hi] when it is an integer, or a float with a whole value; else nullopt.
inline std::optional<int> wholeInt(const nlohmann::json& v, long long lo, long long hi) {
  if (v.is_number_integer()) {
    const long long x = v.is_number_unsigned() && v.get<unsigned long long>() > static_cast<unsigned long long>(hi)
                            ? hi + 1
                            : v.get<long long>();
    if (x < lo || x > hi) return std::nullopt;
    return static_cast<int>(x);
  }
  if (v.is_number_float()) {
    const double x = v.get<double>();
    if (!(x >= static_cast<double>(lo) && x <= static_cast<double>(hi)) || x != std::floor(x)) return std::nullopt;
    return static_cast<int>(x);
  }
  return std::nullopt;
}

// The widest image side a reader accepts (px).
inline constexpr int kMaxImageSide = 65535;

// `v` as an image side in pixels: a whole number in 1..kMaxImageSide, else nullopt.
inline std::optional<int> imageSide(const nlohmann::json& v) { return wholeInt(v, 1, kMaxImageSide); }

}  // namespace dm::io
