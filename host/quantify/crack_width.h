// A crack's width from every view that sees it (DESIGN.md: measured from the images, fused over the views, each
// weighted by its uncertainty). In each view, each profile's deficit D = C w (crack_profile.h) is divided by the
// crack's contrast C: what the pixels show, not a configured constant. The contrast shows where the crack is
// resolved, several blurs wide in a view (its wide parts, its closest views): there the profile has a flat
// middle at the depth C, short of it only by the blur's leak, which its edges' rise measures. (Where the crack
// is narrower, a profile's shape does not tell contrast from width: a blurred bar of width w and contrast C
// looks like one of 2w and C/2 to within any model's error.) A crack that is never resolved takes the run's
// other cracks' median, with their spread as its uncertainty; only a run where no crack is resolved falls
// back to the configured reflectance, with an interval wide enough for any concrete. The widths are then fused
// per 5 mm cell of the crack's surface (inverse-variance over the views), the crack's mean is the mean over its
// cells, and its 95 % interval adds the contrast's uncertainty (shared by all cells) and the scale's to the
// cells' noise.
#pragma once
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include "crack.h"
#include "geom/pose.h"

namespace dm::quantify {

struct CrackView {
  int frame = 0;
  geom::Pose pose;  // world -> camera
  const CrackMeasurement* m = nullptr;
};

// A crack's contrast where it is resolved.
struct CrackContrast {
  double contrast = 0, sigma = 1;  // C and its 1-sigma
  bool shown = false;              // enough resolved profiles to use it
  double blurPx = 0;               // from its resolved profiles' edges (px)
  int profiles = 0;
};

struct WidthCalibration {
  std::vector<CrackContrast> cracks;                 // per crack
  double blurPx = 0;                                 // median over the cracks' views (px)
  bool blurMeasured = false;
  double sceneContrast = 0, sceneContrastSigma = 0;  // over the cracks that show their own contrast
  int cracksWithContrast = 0;
};

// `cracks`: per crack instance, the views it was measured in. Measures each crack's contrast on its resolved
// profiles (flat middle, blur from the edges' rise) and the run's median over the cracks that show one.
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

FusedWidth fuseWidth(const std::vector<CrackView>& views, const CrackContrast& contrast,
                     const WidthCalibration& calibration, const CrackOptions& options);

}  // namespace dm::quantify
