#include "ground_truth.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/classes.h"
#include "io/format_error.h"
#include "io/json_int.h"

namespace dm::eval {

using nlohmann::json;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {
Vector3d vec3(const json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
}  // namespace

GroundTruth readGroundTruth(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw io::FormatError(file.string() + ": cannot be opened");
  GroundTruth gt;
  auto whole = [&](const json& v, const char* what) {
    const auto x = io::wholeInt(v, -1, 1 << 24);
    if (!x) throw io::formatError(file.string(), what, v.dump().substr(0, 32) + " is not a small whole number");
    return *x;
  };
  try {
    const json j = json::parse(in);
    if (j.value("format", "") != "defectmap-synth-gt") throw io::formatError(file.string(), "format", "expected \"defectmap-synth-gt\"");
    for (const auto& s : j.at("surfaces")) {
      synth::Surface f;
      f.id = whole(s.at("id"), "surface id");
      f.name = s.value("name", "");
      f.origin = vec3(s.at("origin"));
      f.u = vec3(s.at("u"));
      f.v = vec3(s.at("v"));
      f.width = s.at("width_mm").get<double>();
      f.height = s.at("height_mm").get<double>();
      if (!(f.width > 0 && f.width <= 1e6 && f.height > 0 && f.height <= 1e6))
        throw io::formatError(file.string(), "surface " + std::to_string(f.id), "width_mm and height_mm must be in (0, 1e6]");
      for (const auto& o : s.at("openings")) f.openings.push_back({o.at(0).get<double>(), o.at(1).get<double>(), o.at(2).get<double>(), o.at(3).get<double>()});
      gt.scene.surfaces.push_back(f);
    }
    for (const auto& e : j.at("defects")) {
      synth::Defect d;
      d.id = whole(e.at("id"), "defect id");
      d.cls = whole(e.at("class"), "class");
      if (d.cls < 0 || d.cls >= kClassCount) throw io::formatError(file.string(), "class", std::to_string(d.cls) + " is not one of the nine classes");
      d.surface = whole(e.at("surface"), "surface");
      d.shape = e.value("shape", "");
      d.group = e.contains("group") ? whole(e["group"], "group") : -1;
      for (const auto& p : e.at("surface_points")) d.points.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
      if (e.contains("widths_mm")) d.widths = e["widths_mm"].get<std::vector<double>>();
      if (d.id != static_cast<int>(gt.defects.size()) || d.surface < 0 || d.surface >= static_cast<int>(gt.scene.surfaces.size()) ||
          (isLineClass(d.cls) && d.widths.size() != d.points.size()))
        throw io::formatError(file.string(), "defect " + std::to_string(d.id), "inconsistent ids, surface or widths");
      synth::measure(d);
      gt.defects.push_back(std::move(d));
    }
  } catch (const json::exception& e) {
    throw io::formatError(file.string(), "", std::string("unexpected content (") + e.what() + ")");
  }
  gt.index = std::make_unique<synth::DefectIndex>(gt.scene, gt.defects, 50.0, 10.0);
  return gt;
}

std::vector<int> GroundTruth::near(const Vector3d& p, double tol) const {
  std::vector<int> out;
  for (std::size_t s = 0; s < scene.surfaces.size(); ++s) {
    const auto& f = scene.surfaces[s];
    const Vector3d d = p - f.origin;
    if (std::abs(d.dot(f.normal())) > tol) continue;
    const Vector2d st(d.dot(f.u), d.dot(f.v));
    for (int id : index->near(static_cast<int>(s), st.x(), st.y())) {
      const auto& g = defects[id];
      if (g.surface != static_cast<int>(s)) continue;
      if (g.contains(st) || g.edgeDistance(st) < tol) out.push_back(id);
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace dm::eval
