// A crack's width from every view that sees it (DESIGN.md: measured from the images, fused over the views, each
// weighted by its uncertainty). Each view's profiles are stacked per 5 mm cell of the crack's surface and the
// blurred-bar model fitted to each stack (bar_fit.h): its deficit C w always, and C and w apart where the bar is
// at least two blurs wide. The run's blur comes first, from the stretches wide enough to show it with the blur
// free (at least ten over the run); every stretch is then fitted again with it held, its uncertainty carried.
// A crack's contrast is the median over the places (5 mm cells) where it is resolved (dark enough for a crack,
// C >= 0.3; each place the median of its views' stretches there), at least three of them, and believed only
// where the crack's stretches it says are resolvable mostly are; a crack that is never resolved takes the run's
// other cracks' median, with their spread (or what cracks span) as its uncertainty; only a run where no crack is
// resolved falls back to the configured reflectance, with an interval wide enough for any concrete. A stretch's
// width is its deficit over the contrast, where it resolves its own weighed against the crack's by their
// variances; the widths are fused per cell over the views (inverse variance), the crack's mean is the mean over
// its cells (its max the widest stretch along it), and its 95 % interval adds the contrast's shared uncertainty
// (the crack's, and the blur's part of a stretch's own) and the scale's to the cells' noise.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bar_fit.h"
#include "crack.h"
#include "geom/pose.h"

namespace dm::quantify {

struct CrackView {
  int frame = 0;
  geom::Pose pose;  // world -> camera
  const CrackMeasurement* m = nullptr;
};

// One stretch of a crack in one view: its profiles in one 5 mm cell of the crack's surface, stacked and fitted
// with the blurred-bar model (bar_fit.h).
struct Stretch {
  int view = 0;                                  // index into the crack's views
  std::uint64_t cell = 0;                        // cell on the crack's plane
  double mmPerPx = 0;                            // mean over its profiles
  double deficitMedian = 0, deficitSigma = 0;    // its profiles' window deficits (px): median, and that median's 1-sigma
  int profiles = 0;
  ProfileStack stack;                            // its profiles stacked, fitted once with the blur free and once held
  double noise = 0;                              // its profiles' mean background noise (relative)
  std::optional<BarFit> fit;                     // with the run's blur held where it was measured
};

// A crack's contrast where it is resolved, and its stretches.
struct CrackContrast {
  double contrast = 0, sigma = 1;  // C and its 1-sigma
  bool shown = false;              // resolved at enough places to use it, and consistent
  int profiles = 0, resolved = 0;  // profiles, and the places (cells) where C and w are apart
  // The stretches wide enough at that contrast to be resolved (three blurs), and how many of them are; a
  // contrast under which too few of them are is not the crack's (nor are its stretches' own).
  int resolvable = 0, resolvableResolved = 0;
  bool consistent = true;
  std::vector<Stretch> stretches;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();  // plane
};

struct WidthCalibration {
  std::vector<CrackContrast> cracks;                 // per crack
  double blurPx = 0;                                 // the camera's blur: median over the run's wide stretches (px)
  double blurSigmaPx = 0;                            // its 1-sigma: the stretches' spread
  bool blurMeasured = false;
  int blurStretches = 0;
  double sceneContrast = 0, sceneContrastSigma = 0;  // over the cracks that show their own contrast
  int cracksWithContrast = 0;
};

// `cracks`: per crack instance, the views it was measured in. Stacks each crack's profiles per view and 5 mm cell
// and fits the bar model to each stack: the run's blur from the stretches wide enough to show it, then each
// stretch again with that blur held; each crack's contrast from its resolved stretches, and the run's median over
// the cracks that show one.
WidthCalibration calibrateWidths(const std::vector<std::vector<CrackView>>& cracks, const CrackOptions& options);

struct FusedWidth {
  Measured mean, max;  // mm, >= 0
  double resolutionLimitMm = 0;
  bool belowResolution = false;
  double contrast = 0, contrastSigma = 0;  // the mean contrast used, 1-sigma
  std::string contrastSource;  // "crack" (its own profiles), "scene" (the run's other cracks), "configured"
  int views = 0, cells = 0, profiles = 0;
  std::map<int, Measured> perView;  // frame -> the mean width that view alone gives
  // The width along the crack: each 5 mm cell's fused width, by its position along the crack's main direction
  // (mm from the first cell), with the cell's own 95 % half-width (the contrast's shared part left out).
  struct Along {
    double atMm = 0, widthMm = 0, uncertaintyMm = 0;
  };
  std::vector<Along> along;
};

// One 5 mm step along a crack's main direction: its cells' widths fused.
struct WidthStep {
  double i = 0, width = 0, var = 0;  // step index, mm (not clamped at 0), its random variance (mm^2)
};

// A crack's max width from its width along it (`steps`, in order of i) and its mean (mm): each step averaged over
// 35 mm of crack and shrunk towards the mean by the share of their spread that is the crack's own, not the
// steps' noise; the 90th percentile of those. `sharedRel`, `scaleRel`: the contrast's and the scale's relative
// 1-sigma, shared by every step.
Measured maxWidthAlong(const std::vector<WidthStep>& steps, double mean, double sharedRel, double scaleRel);

FusedWidth fuseWidth(const std::vector<CrackView>& views, const CrackContrast& contrast,
                     const WidthCalibration& calibration, const CrackOptions& options);

}  // namespace dm::quantify
