#include "config.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>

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

struct Reader {
  const json& j;
  std::string source, section;
  std::set<std::string> used;
  std::string where(const std::string& k) const { return section.empty() ? k : section + "." + k; }
  template <class T>
  void get(const char* key, T& v) {
    if (!j.contains(key)) return;
    used.insert(key);
    try {
      v = j[key].get<T>();
    } catch (const json::exception&) {
      throw io::formatError(source, where(key), "has the wrong type (" + j[key].dump() + ")");
    }
  }
  void path(const char* key, fs::path& v) {
    std::string s;
    get(key, s);
    if (j.contains(key)) v = s;
  }
  template <class T>
  void positive(const char* key, T& v) {
    get(key, v);
    if (j.contains(key) && !(v > 0)) throw io::formatError(source, where(key), "must be > 0");
  }
  void finish() const {
    for (const auto& [k, v] : j.items())
      if (!used.count(k)) throw io::formatError(source, where(k), "unknown key");
  }
};

const json& sectionOf(const json& j, const char* name, const std::string& source) {
  static const json empty = json::object();
  if (!j.contains(name)) return empty;
  if (!j[name].is_object()) throw io::formatError(source, name, "must be a mapping of options");
  return j[name];
}

}  // namespace

void applyConfigJson(const json& j, const std::string& source, RunConfig& c) {
  if (!j.is_object()) throw io::formatError(source, "", "a config is a mapping of sections");
  for (const auto& [k, v] : j.items())
    if (k != "device" && k != "reconstruct" && k != "masks" && k != "vote" && k != "cluster" && k != "quantify" &&
        k != "outputs" && k != "scale")
      throw io::formatError(source, k, "unknown section (device, reconstruct, scale, masks, vote, cluster, quantify, outputs)");
  if (j.contains("device")) {
    if (!j["device"].is_string()) throw io::formatError(source, "device", "must be auto, gpu, lavapipe, ref or an index");
    c.device = j["device"].get<std::string>();
  }
  {
    Reader r{sectionOf(j, "reconstruct", source), source, "reconstruct", {}};
    r.get("poses", c.poses);
    r.get("matcher", c.matcher);
    r.positive("sequential_overlap", c.sequentialOverlap);
    r.positive("sift_max_image_size", c.siftMaxImageSize);
    r.get("colmap", c.colmap);
    r.get("densify", c.densify);
    r.positive("voxel_mm", c.densifyOptions.voxelMm);
    r.get("pixel_step", c.densifyOptions.pixelStep);
    r.get("min_samples", c.densifyOptions.minSamples);
    r.get("max_depth_mm", c.densifyOptions.maxDepthMm);
    r.finish();
    if (c.poses != "auto" && c.poses != "known" && c.poses != "colmap")
      throw io::formatError(source, "reconstruct.poses", "must be auto, known or colmap");
    if (c.matcher != "sequential" && c.matcher != "exhaustive")
      throw io::formatError(source, "reconstruct.matcher", "must be sequential or exhaustive");
  }
  {
    Reader r{sectionOf(j, "scale", source), source, "scale", {}};
    r.positive("mask_scale", c.maskScale);
    r.finish();
  }
  {
    Reader r{sectionOf(j, "masks", source), source, "masks", {}};
    r.get("detector", c.detector);
    r.get("min_confidence", c.minConfidence);
    r.get("class_aliases", c.classAliases);
    r.finish();
    if (c.detector != "masks" && c.detector != "classical")
      throw io::formatError(source, "masks.detector", "must be masks or classical");
  }
  {
    Reader r{sectionOf(j, "vote", source), source, "vote", {}};
    r.positive("tau1", c.vote.tau1);
    r.positive("tau2", c.vote.tau2);
    r.positive("min_views", c.vote.minViews);
    r.get("depth_tol_abs_mm", c.vote.depthTolAbs);
    r.get("depth_tol_rel", c.vote.depthTolRel);
    r.positive("frame_batch", c.frameBatch);
    r.finish();
  }
  {
    Reader r{sectionOf(j, "cluster", source), source, "cluster", {}};
    r.get("eps_mm", c.cluster.eps);
    r.positive("min_pts", c.cluster.minPts);
    r.get("pca_radius_mm", c.cluster.pcaRadius);
    r.get("split_angle_deg", c.cluster.splitAngleDeg);
    r.get("merge_angle_deg", c.cluster.mergeAngleDeg);
    r.get("remerge_gap_mm", c.cluster.remergeGap);
    r.get("min_piece", c.cluster.minPiece);
    r.finish();
  }
  {
    Reader r{sectionOf(j, "quantify", source), source, "quantify", {}};
    r.positive("measure_views", c.measureViews);
    r.positive("crack_interior_reflectance", c.crack.interiorReflectance);
    r.positive("gamma", c.crack.gamma);
    r.get("spur_factor", c.crack.spurFactor);
    r.path("grades", c.grades);
    r.get("standards", c.standards);
    r.finish();
  }
  {
    Reader r{sectionOf(j, "outputs", source), source, "outputs", {}};
    r.get("ifc", c.ifc);
    r.get("html", c.html);
    r.positive("map_pixels_per_metre", c.mapPixelsPerMetre);
    r.finish();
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
  return {{"scene", scene.string()},
          {"out", out.string()},
          {"device", device},
          {"sparse", sparse.string()},
          {"resume", resume},
          {"reconstruct",
           {{"poses", poses},
            {"matcher", matcher},
            {"sequential_overlap", sequentialOverlap},
            {"sift_max_image_size", siftMaxImageSize},
            {"colmap", colmap},
            {"densify", densify},
            {"voxel_mm", densifyOptions.voxelMm},
            {"pixel_step", densifyOptions.pixelStep},
            {"min_samples", densifyOptions.minSamples},
            {"max_depth_mm", densifyOptions.maxDepthMm}}},
          {"scale", {{"mask_scale", maskScale}}},
          {"masks", {{"detector", detector}, {"min_confidence", minConfidence}, {"class_aliases", classAliases}}},
          {"vote",
           {{"tau1", vote.tau1},
            {"tau2", vote.tau2},
            {"min_views", vote.minViews},
            {"depth_tol_abs_mm", vote.depthTolAbs},
            {"depth_tol_rel", vote.depthTolRel},
            {"frame_batch", frameBatch}}},
          {"cluster",
           {{"eps_mm", cluster.eps},
            {"min_pts", cluster.minPts},
            {"pca_radius_mm", cluster.pcaRadius},
            {"split_angle_deg", cluster.splitAngleDeg},
            {"merge_angle_deg", cluster.mergeAngleDeg},
            {"remerge_gap_mm", cluster.remergeGap},
            {"min_piece", cluster.minPiece}}},
          {"quantify",
           {{"measure_views", measureViews},
            {"crack_interior_reflectance", crack.interiorReflectance},
            {"gamma", crack.gamma},
            {"spur_factor", crack.spurFactor},
            {"grades", grades.string()},
            {"standards", standards}}},
          {"outputs", {{"ifc", ifc}, {"html", html}, {"map_pixels_per_metre", mapPixelsPerMetre}}}};
}

}  // namespace dm::run
