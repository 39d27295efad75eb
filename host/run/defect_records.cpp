#include "defect_records.h"

#include <algorithm>
#include <cmath>

#include "cluster/plane_raster.h"
#include "core/classes.h"
#include "quantify/crack_points.h"

namespace dm::run {

namespace {

// Lengths from the points beside the images' (and instead of them when every view cuts the crack, or when the
// points find it longer than any view does).
void pointLengths(quantify::DefectRecord& r, const quantify::InstancePoints& pts, double voxelMm, bool wholeInAView) {
  const auto pl = quantify::crackLengthFromPoints(pts.points, voxelMm);
  const double u = 2 * std::hypot(0.02 * pl.length, 2 * voxelMm);
  const double ue = 2 * std::hypot(0.01 * pl.endToEnd, 2 * voxelMm);
  r.values.push_back({"length_points_mm", pl.length, u, "mm"});
  r.values.push_back({"end_to_end_points_mm", pl.endToEnd, ue, "mm"});
  r.lengthSource = "image";
  // The images' length stands when a view sees the crack whole and its points do not say it is longer: a view
  // whose mask holds only a piece of it (the detector missed the rest there, or saw it too obliquely) is not cut
  // by the image border and yet not whole; the points gather every view's pieces.
  const auto* image = r.find("length_mm");
  if (wholeInAView && image && !(pl.length > image->value + std::hypot(image->uncertainty, u))) return;
  // Widths still come from the images; the lengths from the points.
  r.lengthSource = "points";
  for (auto& v : r.values) {
    if (v.key == "length_mm") v.value = pl.length, v.uncertainty = u;
    if (v.key == "end_to_end_mm") v.value = pl.endToEnd, v.uncertainty = ue;
  }
}

// A crack's length from its trace over every view that detected it (crack_trace.h), in place of the views' or
// the points': the views' median (`length_views_mm`) and the points' stay beside it. Its uncertainty: where each end
// of the trace stops (a quarter of the masks' agreed width, at least two cells) and 3 % of the length, the spread
// of the traces' errors on the development scenes (abutment seeds 31-33 at 1080p: rms 3.0 % over the cracks not
// split at a junction; with 1 % the truth was inside 33 of 49 intervals).
void traceLengths(quantify::DefectRecord& r, const quantify::TraceLength& t) {
  const double end = std::max(0.25 * t.widthMm, 2 * t.cellMm);
  const double u = 1.96 * std::hypot(0.03 * t.length, std::sqrt(2.0) * end);
  const double ue = 1.96 * std::hypot(0.03 * t.endToEnd, std::sqrt(2.0) * end);
  bool hasLength = false, hasEnds = false;
  for (auto& v : r.values) {
    if (v.key == "length_mm") v.value = t.length, v.uncertainty = u, hasLength = true;
    if (v.key == "end_to_end_mm") v.value = t.endToEnd, v.uncertainty = ue, hasEnds = true;
  }
  if (!hasLength) r.values.push_back({"length_mm", t.length, u, "mm"});
  if (!hasEnds) r.values.push_back({"end_to_end_mm", t.endToEnd, ue, "mm"});
  r.lengthSource = "trace";
  r.openEnds = static_cast<int>(std::count_if(t.ends.begin(), t.ends.end(), [](const quantify::TraceEnd& e) { return !e.inSight; }));
}

// An area defect's area from its points beside the images' (and instead of them when every view cuts the defect
// and its points cover more than the views do by more than both uncertainties): their density on its plane
// (cluster/plane_raster.h). Its uncertainty: half a voxel all round an outline of about 4 sqrt(area), and 5 % for
// the gaps the vote leaves where few views agree.
void pointArea(quantify::DefectRecord& r, const cluster::Instance& ci, const quantify::InstancePoints& pts, double voxelMm,
               bool wholeInAView) {
  const double a = cluster::planeRaster(pts.points, nullptr, ci.centroid, ci.axes.col(0), ci.axes.col(1), voxelMm).area();
  const double u = std::hypot(2 * std::sqrt(a) * voxelMm, 0.05 * a);
  r.values.push_back({"area_points_mm2", a, u, "mm2"});
  r.areaSource = "image";
  const auto* image = r.find("area_mm2");
  if (wholeInAView && image) return;
  if (image && !(a > image->value + std::hypot(image->uncertainty, u))) return;
  r.areaSource = "points";
  for (auto& v : r.values)
    if (v.key == "area_mm2") v.value = a, v.uncertainty = u;
}

// An area defect's extent fused over every view that detected it (area_traces.h) beside the images' and the points',
// and instead of them when no view holds the defect whole: each view cut at its border saw a part, so their median
// is short of the whole, and the points cover what the vote kept, on a grid closed by a voxel. Its uncertainty, as the points': half a cell all round an outline
// of about 4 sqrt(area), and 5 % for the vote's gaps and the masks' margin (a model's mask is a few pixels wide of
// the defect; where the views hold it whole, its boundary is refined from the image instead).
void traceArea(quantify::DefectRecord& r, const AreaTrace& t, bool wholeInAView) {
  const double a = t.areaMm2;
  const double u = std::hypot(2 * std::sqrt(a) * t.cellMm, 0.05 * a);
  r.values.push_back({"area_views_mm2", a, u, "mm2"});
  const auto* now = r.find("area_mm2");
  if (wholeInAView || !now) return;
  r.areaOpenShare = t.openShare;
  r.areaSource = "views";
  for (auto& v : r.values)
    if (v.key == "area_mm2") v.value = a, v.uncertainty = u;
}

// The fused width in the record and in each view it came from.
void applyWidth(quantify::DefectRecord& r, const quantify::FusedWidth& w, const quantify::WidthCalibration* cal) {
  r.values.push_back({"mean_width_mm", w.mean.value, w.mean.uncertainty, "mm"});
  r.values.push_back({"max_width_mm", w.max.value, w.max.uncertainty, "mm"});
  for (auto& v : r.views)
    if (const auto it = w.perView.find(v.frame); it != w.perView.end())
      v.values.push_back({"mean_width_mm", it->second.value, it->second.uncertainty, "mm"});
  r.belowResolution = w.belowResolution;
  r.resolutionLimitMm = w.resolutionLimitMm;
  quantify::WidthInfo info;
  info.interiorReflectance = std::clamp(1 - w.contrast, 0.0, 1.0);
  info.reflectanceUncertainty = 1.96 * w.contrastSigma;
  info.contrastSource = w.contrastSource;
  info.blurPx = cal ? cal->blurPx : 0;
  info.blurMeasured = cal && cal->blurMeasured;
  info.views = w.views, info.cells = w.cells, info.profiles = w.profiles;
  for (const auto& a : w.along) info.along.push_back({a.atMm, a.widthMm, a.uncertaintyMm});
  r.width = info;
}

}  // namespace

std::vector<quantify::MeasuredView> wholeViews(int cls, const std::vector<quantify::MeasuredView>& views) {
  std::vector<quantify::MeasuredView> whole;
  for (const auto& v : views)
    if (!v.truncated) whole.push_back(v);
  if (isLineClass(cls)) return whole;
  auto area = [](const quantify::MeasuredView& v) {
    const quantify::Value* a = quantify::findValue(v.values, "area_mm2");
    return a ? a->value : 0.0;
  };
  double cut = 0;
  for (const auto& v : views)
    if (v.truncated) cut = std::max(cut, area(v));
  // Two thirds: views' areas of one defect scatter by a few per cent, and a cut view whose boundary stayed the mask's
  // is larger than the defect by the mask's margin; a view holding a piece holds far less.
  std::erase_if(whole, [&](const quantify::MeasuredView& v) { return area(v) < 2.0 / 3.0 * cut; });
  // Where the image checked some views' boundaries (refined, or the mask found on the image's edge), those: a view
  // where it could not (no contrast there, an implausible cut) carries the mask's margin, a few pixels all round.
  auto checked = [](const quantify::MeasuredView& v) { return v.boundaryChecked; };
  if (std::any_of(whole.begin(), whole.end(), checked)) std::erase_if(whole, [&](const auto& v) { return !checked(v); });
  return whole;
}

quantify::DefectRecord defectRecord(const cluster::Instance& ci, const vote::Labels& labels,
                                    const quantify::InstancePoints& pts, const std::vector<quantify::ViewHits>& views,
                                    const std::map<int, quantify::MeasuredView>& measured, double voxelMm,
                                    const std::vector<quantify::GradeTable>& tables, const FusedOverViews& fused) {
  const auto* trace = fused.trace;
  const auto* width = fused.width;
  quantify::DefectRecord r;
  r.id = ci.id;
  r.cls = ci.cls;
  r.points = ci.points.size();
  r.centroid = ci.centroid;
  r.axes = ci.axes;
  r.extent = ci.extent;
  double vd = 0, vc = 0;
  for (auto p : ci.points) vd += labels.vd[p], vc += labels.vc[p];
  r.meanVd = vd / ci.points.size();
  r.meanVc = vc / ci.points.size();
  for (const auto& h : views)
    if (const auto it = measured.find(h.frame); it != measured.end()) r.views.push_back(it->second);
  // Lengths from the views that see a crack whole; when every view cuts it, or its points find it longer, from its
  // 3D points.
  const std::vector<quantify::MeasuredView> whole = wholeViews(r.cls, r.views);
  r.values = quantify::medianValues(whole.empty() ? r.views : whole);
  const bool traced = isLineClass(r.cls) && trace && trace->length > 0;
  if (const auto* image = r.find("length_mm"); traced && image)
    r.values.push_back({"length_views_mm", image->value, image->uncertainty, "mm"});
  if (isLineClass(r.cls) && !r.views.empty()) pointLengths(r, pts, voxelMm, !whole.empty());
  if (traced) traceLengths(r, *trace);
  if (!isLineClass(r.cls) && !r.views.empty()) pointArea(r, ci, pts, voxelMm, !whole.empty());
  if (!isLineClass(r.cls) && !r.views.empty() && fused.area) traceArea(r, *fused.area, !whole.empty());
  if (isLineClass(r.cls) && width && width->profiles > 0) applyWidth(r, *width, fused.calibration);
  quantify::gradeRecord(r, tables);
  return r;
}

}  // namespace dm::run
