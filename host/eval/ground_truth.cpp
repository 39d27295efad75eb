#include "ground_truth.h"

#include <algorithm>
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
      if (e.contains("interior_reflectance")) d.reflectance = e["interior_reflectance"].get<std::vector<double>>();
      if (d.id != static_cast<int>(gt.defects.size()) || d.surface < 0 || d.surface >= static_cast<int>(gt.scene.surfaces.size()) ||
          (isLineClass(d.cls) && d.widths.size() != d.points.size()) ||
          (!d.reflectance.empty() && d.reflectance.size() != d.points.size()) ||
          std::any_of(d.reflectance.begin(), d.reflectance.end(), [](double r) { return !(r >= 0 && r <= 1); }))
        throw io::formatError(file.string(), "defect " + std::to_string(d.id), "inconsistent ids, surface, widths or interior reflectances");
      synth::measure(d);
      gt.defects.push_back(std::move(d));
    }
    if (j.contains("detector_stats")) {
      const json& st = j["detector_stats"];
      const double r = st.at("recall_with_voting").get<double>(), pr = st.at("precision_with_voting").get<double>();
      if (!(r >= 0 && r <= 1 && pr >= 0 && pr <= 1))
        throw io::formatError(file.string(), "detector_stats", "recall_with_voting and precision_with_voting must be in [0, 1]");
      gt.proxy = DetectorProxy{r, pr};
    }
    if (j.contains("distractors"))
      for (const auto& e : j.at("distractors")) {
        Distractor d;
        d.id = whole(e.at("id"), "distractor id");
        d.kind = e.at("kind").get<std::string>();
        d.surface = whole(e.at("surface"), "distractor surface");
        d.a = Vector2d(e.at("a").at(0).get<double>(), e.at("a").at(1).get<double>());
        d.b = Vector2d(e.at("b").at(0).get<double>(), e.at("b").at(1).get<double>());
        d.angle = e.value("angle", 0.0);
        if (e.contains("frames_seen")) d.framesSeen = whole(e["frames_seen"], "distractor frames_seen");
        if (e.contains("frames_masked")) d.framesMasked = whole(e["frames_masked"], "distractor frames_masked");
        if ((d.kind != "stain" && d.kind != "joint" && d.kind != "tie_hole") || d.id != static_cast<int>(gt.distractors.size()) ||
            d.surface < 0 || d.surface >= static_cast<int>(gt.scene.surfaces.size()))
          throw io::formatError(file.string(), "distractor " + std::to_string(d.id), "unknown kind, surface or inconsistent ids");
        gt.distractors.push_back(std::move(d));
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

bool Distractor::contains(const Vector2d& st, double tol) const {
  if (kind == "joint") {
    const Vector2d ab = b - a;
    const double t = ab.squaredNorm() > 0 ? std::clamp((st - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    return (st - (a + t * ab)).norm() <= 2 + tol;
  }
  if (kind == "tie_hole") return (st - a).norm() <= 1.3 * b.x() + tol;
  const Vector2d d = st - a;
  const double c = std::cos(angle), s = std::sin(angle);
  const double x = c * d.x() + s * d.y(), y = -s * d.x() + c * d.y();  // in the stain's own axes
  const double rx = 1.26 * b.x() + tol, ry = 1.26 * b.y() + tol;  // drawn out to r^2 = 1.6 (texture.cpp)
  return rx > 0 && ry > 0 && (x * x) / (rx * rx) + (y * y) / (ry * ry) <= 1;
}

int GroundTruth::distractorAt(const Vector3d& p, double tol) const {
  for (const auto& d : distractors) {
    const auto& f = scene.surfaces[d.surface];
    const Vector3d r = p - f.origin;
    if (std::abs(r.dot(f.normal())) > tol) continue;
    if (d.contains(Vector2d(r.dot(f.u), r.dot(f.v)), tol)) return d.id;
  }
  return -1;
}

}  // namespace dm::eval
