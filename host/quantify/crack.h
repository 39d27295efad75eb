// Crack measurement in one view (paper 000 §2.6.1, papers 003/004): the region's skeleton (skeleton.h);
// actual length along the skeleton and end-to-end length, measured on the surface (each skeleton point is
// the intersection of its pixel's ray with a plane fitted to the aligned depth around it, so tilt is
// included), and the paper's scale-map length Σ√((du·sx)² + (dv·sy)²); width across the crack at skeleton
// points, from the mask (edge to edge along the normal) and from the image: a crack darkens the pixels it
// covers in proportion to its width, so the intensity deficit integrated across the crack, divided by the
// contrast of a crack interior, is its width in pixels (sub-pixel, and unchanged by the camera's blur).
// Geometric moments and orientation of the region. Every figure carries an uncertainty (95 %).
#pragma once
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

#include "geom/camera.h"
#include "iface/common.h"

namespace dm::quantify {

struct Measured {
  double value = 0;
  double uncertainty = 0;  // half-width of the 95 % interval, same unit
};

struct CrackOptions {
  double spurFactor = 1.5;            // spurs shorter than this x the local width are pruned
  double smoothPx = 1.5;              // Gaussian smoothing of the skeleton chains (sigma, px) before lengths
  double interiorReflectance = 0.22;  // crack interior / surface radiance, used when a crack is too thin to
                                      // show its own (see estimateReflectance)
  double gamma = 2.2;                 // the image's transfer curve (value = 255 * linear^(1/gamma))
  int planeRadiusPx = 12;
  double depthSigmaBaseMm = 0.5, depthSigmaRel = 0.001;  // sensor depth noise (for the uncertainty)
  // Throws std::invalid_argument naming the option (config names) when a value is out of range.
  void check() const;
};

struct CrackMeasurement {
  Measured length, endToEnd, lengthScaleMap;  // mm
  Measured meanWidth, maxWidth;               // mm, from the image intensity
  Measured meanWidthMask, maxWidthMask;       // mm, from the mask edges
  double pixelSizeMm = 0;                     // median footprint of a pixel across the crack (mm)
  double resolutionLimitMm = 0;               // narrowest width the image resolves here (2 sigma of the noise)
  bool belowResolution = false;               // mean width under the limit: reported as "< limit"
  double reflectance = 0;                     // the interior reflectance used
  bool reflectanceMeasured = false;           // estimated from this crack's own wide profiles
  int profiles = 0, skeletonPixels = 0, branches = 0, prunedSpurs = 0;
  double orientationDeg = 0;                  // region's major axis in the image, from +x towards +y
  double eccentricity = 0;                    // from the central moments (0 round, 1 a line)
  double hu[7] = {};                          // Hu moment invariants of the region
  double meanDepthMm = 0;
};

// `region`: CV_8U mask (non-zero inside) at the camera's size; `bgr`: the view's image; `depth`: aligned
// depth (mm, 0 none); `sx`, `sy`: the scale maps (mm/px). Throws std::invalid_argument on size mismatches.
// `rays`: the camera's per-pixel rays (scale::rayMap) when the caller has them; computed otherwise.
CrackMeasurement measureCrack(const cv::Mat& region, const cv::Mat& bgr, const geom::Camera& camera,
                              std::span<const float> depth, std::span<const float> sx, std::span<const float> sy,
                              const CrackOptions& options = {}, std::span<const iface::vec2> rays = {});

}  // namespace dm::quantify
