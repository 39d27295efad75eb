// A crack's profile model fitted to a stack of its profiles (crack_profile.h): a bar of width w (px) and contrast
// C, blurred by a Gaussian of sigma (px: the optics, the pixel and the sampling together),
//   v(s) = 1 - C [Phi((s - x0 + w/2) / sigma) - Phi((s - x0 - w/2) / sigma)],
// v the luminance relative to the background line. The deficit C w is what any profile shows; C and w apart
// only where the crack is wide against the blur, and sigma only where it is wider still. So the fit runs twice
// in a run: with sigma free where cracks are wide (the camera's blur, measured), then with sigma held at that
// value, where C and w separate down to about one blur. The fit's covariance says how well each is known: the
// caller weighs a profile's own contrast against the crack's by it.
#pragma once
#include <optional>
#include <span>
#include <vector>

#include "crack_profile.h"

namespace dm::quantify {

// Profiles of one stretch of a crack in one view, each centred on its own matched centre, averaged on a common
// grid (a tenth trimmed at each end of every bin: a pore beside the crack darkens a few profiles).
struct ProfileStack {
  std::vector<double> s, v;  // bin centre (px from the crack's centre), mean relative luminance
  std::vector<int> n;        // profiles in the bin
  double windowPx = 0;       // the profiles' median deficit window (px)
  int profiles = 0;
};
ProfileStack stackProfiles(std::span<const CrackProfile* const> profiles, double binPx = 0.5);

struct BarFit {
  double x0 = 0, width = 0, contrast = 0, blur = 0;              // px, px, -, px
  double widthSigma = 0, contrastSigma = 0, blurSigma = 0;       // 1-sigma from the fit (blurSigma 0 when held)
  double deficit = 0, deficitSigma = 0;                          // C w (px) and its 1-sigma
  // What the held blur's own uncertainty does to C and w (px; part of their sigmas above, and shared by every
  // stretch fitted with that blur, so it does not average away over them).
  double contrastBlurSigma = 0, widthBlurSigma = 0;
  bool blurHeld = false;
  // Whether C and w are apart: the width known to 15 %. Under that the pair lies on the ridge C w = D, and the
  // linear 1-sigmas of C and w say less than they seem (C's error is skewed: a thinner bar, a darker one).
  bool resolved() const { return widthSigma < 0.15 * width; }
};

// nullopt where the stack holds no crack the model can describe (too few bins, no darkening, no convergence).
// `blur`: held at this sigma (px) when > 0, fitted otherwise; `blurSigma`: how well the held blur is known (px,
// 1-sigma), carried into the width's and contrast's sigmas. `noise`: the profiles' background noise per pixel
// (relative), the floor of the residual's scale.
std::optional<BarFit> fitBar(const ProfileStack& stack, double blur, double blurSigma, double noise);

}  // namespace dm::quantify
