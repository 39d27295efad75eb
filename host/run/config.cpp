#include "config.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <variant>

#include "core/backend.h"
#include "io/format_error.h"

namespace dm::run {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json fromYaml(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map: {
      json j = json::object();
      for (const auto& kv : n) j[kv.first.as<std::string>()] = fromYaml(kv.second);
      return j;
    }
    case YAML::NodeType::Sequence: {
      json j = json::array();
      for (const auto& e : n) j.push_back(fromYaml(e));
      return j;
    }
    case YAML::NodeType::Scalar: {
      const std::string s = n.Scalar();
      if (n.Tag() == "!") return s;  // quoted
      if (s == "true" || s == "yes") return true;
      if (s == "false" || s == "no") return false;
      // Integers only when they fit; anything else numeric is a double, so a range check sees the real value.
      try {
        std::size_t used = 0;
        const long long i = std::stoll(s, &used);
        if (used == s.size()) return i;
      } catch (...) {
      }
      try {
        std::size_t used = 0;
        const double d = std::stod(s, &used);
        if (used == s.size()) return d;
      } catch (...) {
      }
      return s;
    }
    default:
      return nullptr;
  }
}

// ---- every option once: where it lives, its type, its bounds ----

struct Range {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  bool loOpen = false;  // lo itself excluded
};

using Ref = std::variant<std::string*, bool*, int*, std::uint32_t*, double*, float*, fs::path*, std::vector<std::string>*,
                         std::map<std::string, std::string>*>;

struct Option {
  const char* section;  // "" for top-level keys
  const char* key;
  std::function<Ref(RunConfig&)> ref;
  Range range = {};
  std::vector<std::string> choices = {};  // strings: the values allowed (empty: any)
};

#define DM_REF(expr) [](RunConfig& c) -> Ref { return &(c.expr); }

const std::vector<Option>& options() {
  static const std::vector<Option> o = {
      {"", "device", DM_REF(device)},
      {"reconstruct", "poses", DM_REF(poses), {}, {"auto", "known", "colmap"}},
      {"reconstruct", "matcher", DM_REF(matcher), {}, {"sequential", "exhaustive"}},
      {"reconstruct", "sequential_overlap", DM_REF(sequentialOverlap), {1, 10000}},
      {"reconstruct", "sift_max_image_size", DM_REF(siftMaxImageSize), {64, 65536}},
      {"reconstruct", "colmap", DM_REF(colmap)},
      {"reconstruct", "densify", DM_REF(densify)},
      {"reconstruct", "voxel_mm", DM_REF(densifyOptions.voxelMm), {0, 1000, true}},
      {"reconstruct", "pixel_step", DM_REF(densifyOptions.pixelStep), {0, 1024}},
      {"reconstruct", "min_samples", DM_REF(densifyOptions.minSamples), {1, 1000000}},
      {"reconstruct", "max_depth_mm", DM_REF(densifyOptions.maxDepthMm), {0, 1e6}},
      {"scale", "mask_scale", DM_REF(maskScale), {0.0625, 1}},
      {"masks", "detector", DM_REF(detector), {}, {"masks", "classical"}},
      {"masks", "min_confidence", DM_REF(minConfidence), {0, 1}},
      {"masks", "class_aliases", DM_REF(classAliases)},
      {"vote", "tau1", DM_REF(vote.tau1), {0, 1, true}},
      {"vote", "tau2", DM_REF(vote.tau2), {0, 1, true}},
      {"vote", "min_views", DM_REF(vote.minViews), {1, 1000000}},
      {"vote", "unanimous_views", DM_REF(vote.unanimousViews), {0, 1000000}},
      {"vote", "depth_tol_abs_mm", DM_REF(vote.depthTolAbs), {0, 10000}},
      {"vote", "depth_tol_rel", DM_REF(vote.depthTolRel), {0, 0.5}},
      {"vote", "frame_batch", DM_REF(frameBatch), {1, 4096}},
      {"vote", "cull_cell_mm", DM_REF(vote.cullCellMm), {0, 1e6}},
      {"vote", "region_classes", DM_REF(vote.regionClasses)},
      {"vote", "region_plurality", DM_REF(vote.regionPlurality)},
      {"cluster", "eps_mm", DM_REF(cluster.eps), {0, 1e5}},
      {"cluster", "min_pts", DM_REF(cluster.minPts), {1, 1000000}},
      {"cluster", "pca_radius_mm", DM_REF(cluster.pcaRadius), {0, 1e5}},
      {"cluster", "split_angle_deg", DM_REF(cluster.splitAngleDeg), {0, 90, true}},
      {"cluster", "merge_angle_deg", DM_REF(cluster.mergeAngleDeg), {0, 90, true}},
      {"cluster", "remerge_gap_mm", DM_REF(cluster.remergeGap), {0, 1e5}},
      {"cluster", "min_piece", DM_REF(cluster.minPiece), {0, 1000000}},
      {"cluster", "min_crack_length_mm", DM_REF(minSize.crackLengthMm), {0, 1e6}},
      {"cluster", "min_area_mm2", DM_REF(minSize.areaMm2), {0, 1e9}},
      {"quantify", "measure_views", DM_REF(measureViews), {1, 1000}},
      {"quantify", "width_views", DM_REF(widthViews), {1, 1000}},
      {"quantify", "refine_areas", DM_REF(refine.enabled)},
      {"quantify", "refine_band", DM_REF(refine.bandFraction), {0, 0.2}},
      {"quantify", "crack_interior_reflectance", DM_REF(crack.fallbackReflectance), {0, 1, true}},
      {"quantify", "spur_factor", DM_REF(crack.spurFactor), {0, 100}},
      {"quantify", "grades", DM_REF(grades)},
      {"quantify", "standards", DM_REF(standards)},
      {"outputs", "ifc", DM_REF(ifc)},
      {"outputs", "html", DM_REF(html)},
      {"outputs", "las", DM_REF(las)},
      {"outputs", "map_pixels_per_metre", DM_REF(mapPixelsPerMetre), {1, 20000}},
  };
  return o;
}

#undef DM_REF

std::string where(const Option& o) { return *o.section ? std::string(o.section) + "." + o.key : o.key; }

std::string number(double v) {
  std::ostringstream s;
  s.precision(15);
  s << v;
  return s.str();
}

std::string rangeText(const Range& r, bool integer) {
  return std::string(integer ? "an integer" : "a number") + (r.loOpen ? " > " : " from ") + number(r.lo) +
         (std::isinf(r.hi) ? "" : (r.loOpen ? " and <= " : " to ") + number(r.hi));
}

// A number from the config: integers must be written as integers, and both must lie in the option's range.
template <class T>
T numberOf(const json& v, const Option& o, const std::string& source) {
  constexpr bool integer = std::is_integral_v<T>;
  const bool ok = integer ? v.is_number_integer() : v.is_number();
  const double d = ok ? v.get<double>() : 0;
  const bool inRange = ok && std::isfinite(d) && (o.range.loOpen ? d > o.range.lo : d >= o.range.lo) && d <= o.range.hi;
  if (!inRange) throw io::formatError(source, where(o), "must be " + rangeText(o.range, integer) + " (got " + v.dump() + ")");
  if constexpr (integer) return static_cast<T>(v.get<long long>());
  return static_cast<T>(d);
}

void apply(const json& v, const Option& o, const std::string& source, RunConfig& c) {
  auto wrongType = [&](const char* expected) { return io::formatError(source, where(o), std::string("must be ") + expected + " (got " + v.dump() + ")"); };
  std::visit(
      [&](auto* p) {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, bool>) {
          if (!v.is_boolean()) throw wrongType("true or false");
          *p = v.get<bool>();
        } else if constexpr (std::is_arithmetic_v<T>) {
          *p = numberOf<T>(v, o, source);
        } else if constexpr (std::is_same_v<T, std::string> || std::is_same_v<T, fs::path>) {
          if (!v.is_string()) throw wrongType("a string");
          const std::string s = v.get<std::string>();
          if (!o.choices.empty() && std::find(o.choices.begin(), o.choices.end(), s) == o.choices.end()) {
            std::string list;
            for (const auto& ch : o.choices) list += (list.empty() ? "" : ", ") + ch;
            throw io::formatError(source, where(o), "must be one of " + list + " (got " + v.dump() + ")");
          }
          *p = s;
        } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
          if (!v.is_array() || !std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_string(); }))
            throw wrongType("a list of strings");
          *p = v.get<std::vector<std::string>>();
        } else {
          if (!v.is_object() || !std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_string(); }))
            throw wrongType("a mapping of names to class names");
          *p = v.get<std::map<std::string, std::string>>();
        }
      },
      o.ref(c));
}

json valueOf(const Option& o, const RunConfig& c) {
  RunConfig& m = const_cast<RunConfig&>(c);  // read only: the accessors are shared with apply()
  return std::visit(
      [](auto* p) -> json {
        using T = std::remove_pointer_t<decltype(p)>;
        if constexpr (std::is_same_v<T, fs::path>) return p->string();
        else return *p;
      },
      o.ref(m));
}

const Option* find(const std::string& section, const std::string& key) {
  for (const auto& o : options())
    if (section == o.section && key == o.key) return &o;
  return nullptr;
}

bool isSection(const std::string& name) {
  for (const auto& o : options())
    if (name == o.section) return true;
  return false;
}

}  // namespace

void applyConfigJson(const json& j, const std::string& source, RunConfig& c) {
  if (!j.is_object()) throw io::formatError(source, "", "a config is a mapping of sections");
  for (const auto& [k, v] : j.items()) {
    if (const Option* o = find("", k)) {
      apply(v, *o, source, c);
      if (k == "device" && !c.device.empty() && !Backend::validSpec(c.device))
        throw io::formatError(source, k, "'" + c.device + "': expected auto, gpu, lavapipe, ref or a device index");
      continue;
    }
    if (!isSection(k))
      throw io::formatError(source, k, "unknown section (device, reconstruct, scale, masks, vote, cluster, quantify, outputs)");
    if (!v.is_object()) throw io::formatError(source, k, "must be a mapping of options");
    for (const auto& [key, value] : v.items()) {
      const Option* o = find(k, key);
      if (!o) throw io::formatError(source, k + "." + key, "unknown key");
      apply(value, *o, source, c);
    }
  }
}

void applyConfigFile(const fs::path& file, RunConfig& c) {
  std::ifstream in(file);
  if (!in) throw io::FormatError(file.string() + ": cannot be opened");
  json j;
  try {
    j = fromYaml(YAML::Load(in));
  } catch (const YAML::Exception& e) {
    throw io::FormatError(file.string() + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (j.is_null()) return;  // an empty file
  applyConfigJson(j, file.string(), c);
}

json RunConfig::toJson() const {
  json j = {{"scene", scene.string()}, {"out", out.string()}, {"sparse", sparse.string()}, {"resume", resume}};
  for (const auto& o : options()) {
    if (*o.section) j[o.section][o.key] = valueOf(o, *this);
    else j[o.key] = valueOf(o, *this);
  }
  return j;
}

void RunConfig::check() const {
  // Values set in code rather than read from a file get the same range checks.
  const json j = toJson();
  RunConfig scratch;
  for (const auto& o : options()) apply(*o.section ? j[o.section][o.key] : j[o.key], o, "options", scratch);
  vote.check();  // what a range alone does not say (unanimous_views 1)
  if (!device.empty() && !Backend::validSpec(device))
    throw std::invalid_argument("device '" + device + "': expected auto, gpu, lavapipe, ref or a device index");
}

}  // namespace dm::run
