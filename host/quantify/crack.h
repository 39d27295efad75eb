// Crack measurement in one view (paper 000 §2.6.1, papers 003/004): the region's skeleton (skeleton.h);
// actual length along the skeleton and end-to-end length, measured on the surface (each skeleton point is
// the intersection of its pixel's ray with a plane fitted to the aligned depth around it, so tilt is
// included), and the paper's scale-map length Σ√((du·sx)² + (dv·sy)²); the width from the mask (edge to edge
// along the normal); geometric moments and orientation; and the profiles across the crack in linear light
// (crack_profile.h) from which crack_width.h measures the width, fused over every view that sees the crack.
// The region only says where to look: each profile finds the crack's centre, extent and background itself.
#pragma once
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "core/transfer.h"
#include "crack_profile.h"
#include "geom/camera.h"
#include "iface/common.h"

namespace dm::quantify {

struct Measured {
  double value = 0;
  double uncertainty = 0;  // half-width of the 95 % interval, same unit
};

struct CrackOptions {
  double spurFactor = 1.5;   // spurs shorter than this x the local width are pruned
  double smoothPx = 1.5;     // Gaussian smoothing of the skeleton chains (sigma, px) before lengths
  int planeRadiusPx = 12;
  double depthSigmaBaseMm = 0.5, depthSigmaRel = 0.001;  // sensor depth noise (for the uncertainty)
  double profileStepPx = 2;  // skeleton pixels between profiles
  TransferCurve transfer;    // the images' transfer curve (the dataset's "transfer")
  // Used only when no crack of the run shows its own contrast anywhere: the interior reflectance assumed, with
  // an interval wide enough for any concrete (reported as configured, not measured).
  double fallbackReflectance = 0.35;
  // Throws std::invalid_argument naming the option (config names) when a value is out of range.
  void check() const;
};

// A profile across the crack, placed on the surface.
struct ViewProfile {
  CrackProfile profile;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // the crack's centre on the surface, camera frame (mm)
  double mmPerPx = 0;                               // surface mm per pixel across the crack there
  int chain = 0;
  std::size_t order = 0;                            // along its chain
};

struct CrackMeasurement {
  Measured length, endToEnd, lengthScaleMap;  // mm
  Measured meanWidthMask, maxWidthMask;       // mm, from the mask edges
  double pixelSizeMm = 0;                     // median footprint of a pixel across the crack (mm)
  double meanDepthMm = 0;
  int skeletonPixels = 0, branches = 0, prunedSpurs = 0;
  double orientationDeg = 0;                  // region's major axis in the image, [0, 180) from +x towards +y
  double eccentricity = 0;                    // from the central moments (0 round, 1 a line)
  double hu[7] = {};                          // Hu moment invariants of the region
  std::vector<ViewProfile> profiles;          // every profileStepPx skeleton pixels where one could be measured
};

// `region`: CV_8U mask (non-zero inside) at the camera's size; `bgr`: the view's image; `depth`: aligned
// depth (mm, 0 none); `sx`, `sy`: the scale maps (mm/px). Throws std::invalid_argument on size mismatches.
// `rays`: the camera's per-pixel rays (scale::rayMap) when the caller has them; computed otherwise.
// `others`: CV_8U, non-zero on the pixels of other cracks (the class's mask beyond this region), or empty: a
// profile whose window reaches one of them, or a junction of this crack's own skeleton, measures two cracks
// and is left out.
CrackMeasurement measureCrack(const cv::Mat& region, const cv::Mat& bgr, const geom::Camera& camera,
                              std::span<const float> depth, std::span<const float> sx, std::span<const float> sy,
                              const CrackOptions& options = {}, std::span<const iface::vec2> rays = {},
                              const cv::Mat& others = cv::Mat());

}  // namespace dm::quantify
