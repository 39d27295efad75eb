#include "width_split.h"

#include <cmath>

namespace dm::eval {

std::optional<WidthSplit> splitWidth(const synth::Defect& t, double meanWidthMm, double reflectanceUsed) {
  const std::size_t n = t.points.size();
  if (n < 2 || t.widths.size() != n || t.reflectance.size() != n || !(t.meanWidth > 0)) return std::nullopt;
  // The true deficit, each segment by its length, as synth::measure sums the crack's area from its widths.
  double deficit = 0;
  for (std::size_t i = 0; i + 1 < n; ++i)
    deficit += (t.points[i + 1] - t.points[i]).norm() * 0.5 *
               (t.widths[i] * (1 - t.reflectance[i]) + t.widths[i + 1] * (1 - t.reflectance[i + 1]));
  const double cUsed = 1 - reflectanceUsed;
  if (!(t.area > 0) || !(deficit > 0) || !(cUsed > 0) || !std::isfinite(meanWidthMm)) return std::nullopt;
  WidthSplit s;
  s.contrastUsed = cUsed;
  s.contrastTruth = deficit / t.area;
  s.contrastRatio = s.contrastTruth / cUsed;
  s.deficitRatio = meanWidthMm * cUsed / (t.meanWidth * s.contrastTruth);
  return s;
}

}  // namespace dm::eval
