#include "defects_json.h"

#include <map>

#include "defects_schema.h"
#include "core/classes.h"

namespace dm::report {

using nlohmann::json;

namespace {

json vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

json values(const std::vector<quantify::Value>& vs) {
  json j = json::object();
  for (const auto& v : vs) j[v.key] = {{"value", v.value}, {"uncertainty", v.uncertainty}, {"unit", v.unit}};
  return j;
}

// One view a defect was measured in: where, its region there and where its boundary came from, its figures.
json viewJson(const quantify::MeasuredView& v) {
  return {{"frame", v.frame},
          {"image", v.image},
          {"hits", v.hits},
          {"distance_mm", v.distanceMm},
          {"region", {{"bbox", {v.box.x, v.box.y, v.box.width, v.box.height}},
                      {"pixels", v.regionPixels},
                      {"boundary", v.boundary},
                      {"boundary_note", v.boundaryNote.empty() ? json(nullptr) : json(v.boundaryNote)},
                      {"mask_pixels", v.maskPixels},
                      {"margin_px", v.marginPx ? json(*v.marginPx) : json(nullptr)},
                      {"components", v.regionComponents}}},
          {"truncated", v.truncated},
          {"measurements", values(v.values)}};
}

// One defect: where it is, its vote, its views, its measurements and its grades.
json defectJson(const quantify::DefectRecord& d) {
  json e;
  e["id"] = d.id;
  e["class"] = d.cls;
  e["class_name"] = std::string(kClassNames[d.cls]);
  e["points"] = d.points;
  e["centroid_mm"] = vec3(d.centroid);
  e["extent_mm"] = vec3(d.extent);
  e["axes"] = {vec3(d.axes.col(0)), vec3(d.axes.col(1)), vec3(d.axes.col(2))};
  e["vote"] = {{"mean_vd", d.meanVd}, {"mean_vc", d.meanVc}};
  e["views"] = json::array();
  for (const auto& v : d.views) e["views"].push_back(viewJson(v));
  e["representative"] = d.views.empty() ? json(nullptr) : e["views"][0];
  e["measurements"] = values(d.values);
  e["below_resolution"] = d.belowResolution;
  if (isLineClass(d.cls)) {
    e["resolution_limit_mm"] = d.resolutionLimitMm;
    e["length_source"] = d.lengthSource.empty() ? json(nullptr) : json(d.lengthSource);
    e["length_open_ends"] = d.openEnds;
    if (d.width)
      e["width_calibration"] = {{"interior_reflectance", d.width->interiorReflectance},
                                {"interior_reflectance_uncertainty", d.width->reflectanceUncertainty},
                                {"contrast_source", d.width->contrastSource},
                                {"blur_px", d.width->blurPx},
                                {"blur_measured", d.width->blurMeasured},
                                {"views", d.width->views},
                                {"cells", d.width->cells},
                                {"profiles", d.width->profiles},
                                {"width_along", d.width->along}};
  } else {
    e["area_source"] = d.areaSource.empty() ? json(nullptr) : json(d.areaSource);
    e["area_open_share"] = d.areaOpenShare;
  }
  e["grades"] = json::array();
  for (const auto& g : d.grades)
    e["grades"].push_back({{"standard", g.standard}, {"grade", g.grade}, {"borderline", g.borderline},
                           {"other_grade", g.borderline ? json(g.otherGrade) : json(nullptr)}});
  return e;
}

json maskMarginJson(const quantify::MaskMargin& mm) {
  return {{"calibrated", mm.calibrated},
          {"px", mm.calibrated ? json(mm.px) : json(nullptr)},
          {"spread_px", mm.calibrated ? json(mm.spreadPx) : json(nullptr)},
          {"views", mm.views},
          {"defects", mm.defects}};
}

}  // namespace

std::string defectsSchema() { return kDefectsSchema; }

json defectsJson(const std::vector<quantify::DefectRecord>& defects, const DefectsSummary& s,
                 const std::vector<quantify::GradeTable>& standards) {
  json j;
  j["format"] = "defectmap-defects";
  j["version"] = 1;
  j["units"] = {{"length", "mm"}, {"area", "mm2"}, {"angle", "deg"}};
  j["scene"] = s.scene;
  j["poses"] = s.poses;
  j["frames"] = s.frames;
  j["frames_used"] = s.framesUsed;
  j["points"] = s.points;
  j["defect_points"] = s.defectPoints;
  if (!s.pointsHash.empty()) j["points_file"] = {{"name", "points.ply"}, {"xxh3_64", s.pointsHash}};
  j["class_names"] = json::array();
  for (auto n : kClassNames) j["class_names"].push_back(std::string(n));
  j["standards"] = json::array();
  for (const auto& t : standards) j["standards"].push_back({{"id", t.id}, {"title", t.title}, {"source", t.source}});
  std::map<std::string, int> byClass;
  std::map<std::string, std::map<std::string, int>> byGrade;
  j["defects"] = json::array();
  for (const auto& d : defects) {
    ++byClass[std::string(kClassNames[d.cls])];
    for (const auto& g : d.grades) ++byGrade[g.standard][g.grade];
    j["defects"].push_back(defectJson(d));
  }
  j["summary"] = {{"defects", defects.size()}, {"by_class", byClass}, {"by_grade", byGrade}};
  j["mask_margin"] = maskMarginJson(s.maskMargin);
  return j;
}

}  // namespace dm::report
