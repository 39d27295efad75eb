// The nine defect classes of paper 000 (DESIGN.md order): id, machine name, the name a report shows, the colour
// every output draws it in, and whether it is measured as a line (length and width) or as an area. A mask
// raster sets bit c for class c. Every stage takes the classes from here.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

namespace dm {

enum class ClassKind { Line, Area };

struct DefectClass {
  int id;
  std::string_view name;   // machine name: defects.json, masks' class names, grade tables
  std::string_view label;  // for people: reports and maps
  std::array<std::uint8_t, 3> rgb;
  ClassKind kind;
};

inline constexpr int kClassCount = 9;
inline constexpr int kCrack = 0;

inline constexpr std::array<DefectClass, kClassCount> kClasses = {{
    {0, "crack", "crack", {220, 20, 60}, ClassKind::Line},                                 // crimson
    {1, "detachment", "detachment", {255, 140, 0}, ClassKind::Area},                       // orange
    {2, "spalling", "spalling", {139, 69, 19}, ClassKind::Area},                           // brown
    {3, "rebar_exposure", "rebar exposure", {178, 34, 178}, ClassKind::Area},              // purple
    {4, "material_separation", "material separation", {0, 128, 128}, ClassKind::Area},     // teal
    {5, "damage", "damage", {30, 144, 255}, ClassKind::Area},                              // blue
    {6, "leak", "leak", {0, 170, 0}, ClassKind::Area},                                     // green
    {7, "lifting", "lifting", {200, 200, 0}, ClassKind::Area},                             // olive
    {8, "efflorescence", "efflorescence", {0, 200, 255}, ClassKind::Area},                 // cyan
}};

// The machine names in class order (what gt.json and defects.json list as class_names).
inline constexpr std::array<std::string_view, kClassCount> kClassNames = [] {
  std::array<std::string_view, kClassCount> n{};
  for (int i = 0; i < kClassCount; ++i) n[i] = kClasses[i].name;
  return n;
}();

inline bool isLineClass(int cls) { return cls >= 0 && cls < kClassCount && kClasses[cls].kind == ClassKind::Line; }

// The class of a machine name; nullopt when it is none of the nine.
inline std::optional<int> classIndex(std::string_view name) {
  for (const auto& c : kClasses)
    if (c.name == name) return c.id;
  return std::nullopt;
}

// RGB of a class; a value outside 0..8 gets the last class's colour rather than reading past the table.
inline std::array<std::uint8_t, 3> classColour(int cls) {
  return kClasses[cls < 0 ? 0 : cls >= kClassCount ? kClassCount - 1 : cls].rgb;
}

}  // namespace dm
