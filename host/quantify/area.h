// Area measurement of a defect region in one view (paper 000 §2.6.2): the area_integrate kernel (on the run's
// backend) over the region, once over the paper's Σ sx·sy (exact only for a surface
// facing the camera) and once over the tilt-aware footprint area; the region's extent on the surface
// (principal axes of its back-projected pixels, 2nd-98th percentile); and a 95 % uncertainty from the
// boundary (half a pixel all round) and the depth noise.
// Where the region's back-projected depth lies on one plane (within three sigmas of the depth noise), a pixel whose
// mapped footprint departs from that plane's (its corners unprojected through the lens onto the plane) by more
// than a tenth, or that has none, takes the plane's: the footprint map takes a pixel's surface normal from chords
// four depth pixels long, which near a concave corner (a wall meeting a footing, a web meeting a deck) reach onto
// the other face. Elsewhere the map stays: its per-pixel normals' noise averages out over a region, one plane's
// tilt error would not. The map's own sum stays beside it (`areaFootprintMap`).
#pragma once
#include <opencv2/core.hpp>
#include <span>

#include "crack.h"
#include "geom/camera.h"

namespace dm {
class Backend;
}

namespace dm::quantify {

struct AreaOptions {
  double depthSigmaBaseMm = 0.5, depthSigmaRel = 0.001;
  bool planeFootprint = true;  // the region's own plane's area where its depth lies on one (false: the map's always)
};

struct AreaMeasurement {
  Measured area;             // mm², tilt-aware footprint (the region's plane's where it lies on one)
  Measured areaScaleMap;     // mm², Σ sx·sy
  double areaFootprintMap = 0;  // mm², Σ of the footprint map (scale_map) over the region
  bool footprintFromPlane = false;
  double planeRmsMm = 0;     // the region's depth points about their plane (RMS)
  Measured length, width;  // mm, extent along the region's major and minor surface axes
  std::uint64_t pixels = 0, validPixels = 0;  // region pixels, and those with a footprint (not at a depth edge)
  double perimeterPx = 0;
  double meanDepthMm = 0;
  double pixelSizeMm = 0;
};

// `region`: CV_8U (non-zero inside) at the maps' size; `depth`, `sx`, `sy`, `area` from the scale-map stage.
// Pixels without a footprint (near depth edges) get the region's mean footprint.
AreaMeasurement measureArea(Backend& backend, const cv::Mat& region, const geom::Camera& camera,
                            std::span<const float> depth, std::span<const float> sx, std::span<const float> sy,
                            std::span<const float> area, const AreaOptions& options = {});

}  // namespace dm::quantify
