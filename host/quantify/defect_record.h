// One defect as the pipeline reports it: where it is, how it was voted, where it was measured, what was
// measured (the median over the views it was measured in, each view's own figures kept) and its grades.
#pragma once
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "area.h"
#include "crack.h"
#include "grades.h"
#include "views.h"

namespace dm::quantify {

struct Value {
  std::string key;  // e.g. "mean_width_mm"
  double value = 0, uncertainty = 0;
  std::string unit;  // "mm", "mm2", "deg"
};

// The value of that key, or null.
inline const Value* findValue(const std::vector<Value>& values, const std::string& key) {
  for (const auto& v : values)
    if (v.key == key) return &v;
  return nullptr;
}

struct MeasuredView {
  int frame = 0;
  std::string image;
  int hits = 0;
  double distanceMm = 0;
  cv::Rect box;
  int regionPixels = 0, regionComponents = 0;
  std::vector<Value> values;
  bool belowResolution = false;
  double resolutionLimitMm = 0;
  bool truncated = false;  // the region touches the image border: the defect continues outside the view
  // Where the region's boundary came from: "image" (refined, region_refine.h) or "mask" (as the detector drew
  // it; `boundaryNote` says why when a refinement was tried); maskPixels: the mask's pixels before refining.
  std::string boundary = "mask", boundaryNote;
  bool boundaryChecked = false;  // the image checked it: refined, or the mask found on the image's edge
  int maskPixels = 0;
  // Where the image could not check the mask: the run's mask margin (mask_margin.h) it was eroded by (> 0) or
  // dilated by (< 0) before its area was taken; nullopt where none was applied.
  std::optional<double> marginPx;
  // For the report's drawing: the crack's skeleton is not kept; the region outline is redrawn from the mask.
};

// How a crack's width was measured (crack_width.h).
struct WidthInfo {
  double interiorReflectance = 0, reflectanceUncertainty = 0;  // 1 - contrast, and its 95 % half-width
  std::string contrastSource;  // "crack", "scene" or "configured"
  double blurPx = 0;
  bool blurMeasured = false;
  int views = 0, cells = 0, profiles = 0;
  std::vector<std::array<double, 3>> along;  // (mm along the crack, width mm, its 95 % half-width mm) per cell
};

// An area defect whose outline no view that detected it saw past over this share or more is reported as at least
// its area: the views' extent stops at their image borders there.
constexpr double kAreaOpenShare = 0.05;

struct DefectRecord {
  int id = 0, cls = 0;
  std::size_t points = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), extent = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  double meanVd = 0, meanVc = 0;
  std::vector<MeasuredView> views;  // best first; views[0] is the representative image
  std::vector<Value> values;        // medians over views
  bool belowResolution = false;
  double resolutionLimitMm = 0;
  std::string lengthSource;  // cracks: "image" (a view sees it whole) or "points" (no view holds it whole)
  int openEnds = 0;          // cracks traced: free ends no view that detected it saw past (its length a lower bound)
  std::string areaSource;    // area defects: "image", or "points" (every view cuts it and its points cover more)
  double areaOpenShare = 0;  // area defects: the share of its outline no view that detected it saw past (a lower
                             // bound where kAreaOpenShare or more); 0 when a view holds it whole
  std::optional<WidthInfo> width;  // cracks
  std::vector<Grade> grades;
  const Value* find(const std::string& key) const { return findValue(values, key); }
};

std::vector<Value> crackValues(const CrackMeasurement& m);
std::vector<Value> areaValues(const AreaMeasurement& m);
// Per key, the median value over the views that measured it; its uncertainty the median of theirs combined with
// their disagreement (the median's 95 % half-width from their scatter) for values that carry one.
std::vector<Value> medianValues(const std::vector<MeasuredView>& views);
// Grades by every table of the record's class whose measure it has; a crack of no length is not graded.
void gradeRecord(DefectRecord& r, const std::vector<GradeTable>& tables);

}  // namespace dm::quantify
