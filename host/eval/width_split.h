// A crack's mean-width error split in two (issue 15): the estimator's width is a deficit (the light the crack takes
// from the profile, C w) over a contrast C, so its ratio to the truth is the product of
//   the deficit ratio:  the deficit it measured (its width times the contrast it used) over the crack's true mean
//                       deficit (the widths times 1 - the interior reflectance, along the crack), and
//   the contrast ratio: the crack's true contrast (its deficit-weighted mean) over the one it used,
// so that an error from the images (the deficit) is told from one from the contrast a thin crack cannot show.
#pragma once
#include <optional>

#include "synth/defects.h"

namespace dm::eval {

struct WidthSplit {
  double contrastUsed = 0, contrastTruth = 0;  // C = 1 - interior reflectance
  double deficitRatio = 0, contrastRatio = 0;  // estimate / truth = deficitRatio * contrastRatio
};

// `truth`: a crack measured by synth::measure with its interior reflectance per vertex (gt.json); `meanWidthMm`:
// the estimate; `reflectanceUsed`: the interior reflectance its width used (defects.json width_calibration).
// nullopt where the truth carries no reflectance, or where either contrast or the truth's width is not positive.
std::optional<WidthSplit> splitWidth(const synth::Defect& truth, double meanWidthMm, double reflectanceUsed);

}  // namespace dm::eval
