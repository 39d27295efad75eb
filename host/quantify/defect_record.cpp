#include "defect_record.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/classes.h"

namespace dm::quantify {

std::vector<Value> crackValues(const CrackMeasurement& m) {
  return {{"length_mm", m.length.value, m.length.uncertainty, "mm"},
          {"end_to_end_mm", m.endToEnd.value, m.endToEnd.uncertainty, "mm"},
          {"length_scale_map_mm", m.lengthScaleMap.value, m.lengthScaleMap.uncertainty, "mm"},
          {"mean_width_mask_mm", m.meanWidthMask.value, m.meanWidthMask.uncertainty, "mm"},
          {"max_width_mask_mm", m.maxWidthMask.value, m.maxWidthMask.uncertainty, "mm"},
          {"orientation_deg", m.orientationDeg, 0, "deg"},
          {"eccentricity", m.eccentricity, 0, ""},
          {"pixel_size_mm", m.pixelSizeMm, 0, "mm"}};
}

std::vector<Value> areaValues(const AreaMeasurement& m) {
  return {{"area_mm2", m.area.value, m.area.uncertainty, "mm2"},
          {"area_scale_map_mm2", m.areaScaleMap.value, m.areaScaleMap.uncertainty, "mm2"},
          {"area_footprint_map_mm2", m.areaFootprintMap, m.area.uncertainty, "mm2"},
          {"length_mm", m.length.value, m.length.uncertainty, "mm"},
          {"width_mm", m.width.value, m.width.uncertainty, "mm"},
          {"pixel_size_mm", m.pixelSizeMm, 0, "mm"}};
}

std::vector<Value> medianValues(const std::vector<MeasuredView>& views) {
  std::vector<std::string> order;
  std::map<std::string, std::vector<const Value*>> byKey;
  for (const auto& v : views)
    for (const auto& x : v.values) {
      if (!byKey.count(x.key)) order.push_back(x.key);
      byKey[x.key].push_back(&x);
    }
  std::vector<Value> out;
  for (const auto& k : order) {
    auto& xs = byKey[k];
    std::vector<double> val, unc;
    for (const auto* x : xs) val.push_back(x->value), unc.push_back(x->uncertainty);
    auto med = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      const std::size_t n = v.size();
      return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    };
    const double m = med(val);
    double u = med(unc);
    // The views' disagreement: the median's 95 % half-width from their scatter (1.96 x 1.2533 x 1.4826 MAD /
    // sqrt(n), the median's standard error for normal scatter), in quadrature with a view's own uncertainty.
    // Only for measured values (those that carry an uncertainty): a pixel size differs between views by design.
    if (xs.size() >= 2 && u > 0) {
      std::vector<double> dev;
      for (double x : val) dev.push_back(std::abs(x - m));
      const double spread = 1.96 * 1.2533 * 1.4826 * med(dev) / std::sqrt(static_cast<double>(xs.size()));
      u = std::hypot(u, spread);
    }
    out.push_back({k, m, u, xs.front()->unit});
  }
  return out;
}

void gradeRecord(DefectRecord& r, const std::vector<GradeTable>& tables) {
  r.grades.clear();
  if (isLineClass(r.cls)) {
    const Value* len = r.find("length_mm");
    if (!len || !(len->value > 0)) return;
  }
  for (const auto& t : tables) {
    if (t.cls != r.cls) continue;
    const Value* v = r.find(t.measure);
    if (!v) continue;
    r.grades.push_back(grade(t, v->value, v->uncertainty));
  }
}

}  // namespace dm::quantify
