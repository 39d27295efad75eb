// The nine defect classes of paper 000, in DESIGN.md order; a mask raster sets bit c for class c.
#pragma once
#include <array>
#include <optional>
#include <string_view>

namespace dm {

inline constexpr int kClassCount = 9;
inline constexpr std::array<std::string_view, kClassCount> kClassNames = {
    "crack",  "detachment", "spalling", "rebar_exposure", "material_separation",
    "damage", "leak",       "lifting",  "efflorescence"};

inline std::optional<int> classIndex(std::string_view name) {
  for (int i = 0; i < kClassCount; ++i)
    if (kClassNames[i] == name) return i;
  return std::nullopt;
}

}  // namespace dm
