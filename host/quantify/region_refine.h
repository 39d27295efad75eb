// An area defect's region in one view, refined from what the image shows (paper 001 refines with GrabCut seeded
// by the mask): a segmentation model's mask is a few pixels too wide or too narrow and coarse at its input scale,
// and an area measured on it inherits that. GrabCut (OpenCV) fits colour models to the mask's inside and its
// surroundings and cuts the boundary between them:
//   definitely background: beyond a band around the mask;  probably background: the band outside the mask;
//   probably defect: the mask within a band of its edge;  definitely defect: the mask's core (when it has one).
// The band is `bandFraction` of the image width (a model's boundary error scales with its input, not with the
// defect), doubled (up to `bandWidenings` times) while the cut presses on its limits: on 30 % of the core's edge
// or of the outer edge the image says the mask is off by more than the band. The cut is kept only when it is plausible: the defect still overlaps its core, its colours stand
// apart from those just outside it (minSeparation), its outline separates the image better than the mask's
// (preferCut: the colours in a narrow band inside against those outside; an exact mask stays as it is), and its
// area is within [minRatio, maxRatio] of the mask's; otherwise the mask stands, and `refined` says so. The cut's
// boundary is then snapped to where the image is half way between the defect and the surface; on a mottled defect
// (pores in a paler matrix), whose pixels are not each one or the other, to where the mean colour along the
// whole boundary says the defect's share of the pixels is.
#pragma once
#include <opencv2/core.hpp>
#include <string>

namespace dm::quantify {

struct RefineOptions {
  bool enabled = true;
  double bandFraction = 0.006;  // of the image width (1080p: 12 px)
  int bandWidenings = 2;
  int minBandPx = 3;
  int iterations = 4;
  double minRatio = 0.45, maxRatio = 1.6;  // refined / mask pixels
  double minSeparation = 1.0;  // the cut's inside against the band outside it: mean distance / pooled spread
  double preferCut = 1.1;  // the cut replaces the mask when its outline separates the image this much better
  double snapSeparation = 3.0;  // the boundary snapped to half way where the local means stand this far apart
  int maxSidePx = 360;  // the window is downscaled to this for the colour models and the cut
};

struct RefinedRegion {
  cv::Mat mask;      // CV_8U, 255 inside, the image's size: the refined region, or the mask when not refined
  bool refined = false;
  bool confirmed = false;  // not refined because the mask's outline already sits on the image's edge
  int maskPixels = 0, refinedPixels = 0;  // the mask's and the cut's (refinedPixels 0 when no cut was made)
  std::string reason;                     // why the mask stands, when it does
  int bandPx = 0;                         // the band tried first (the mask's expected error), 0 when none was
};

// `bgr`: the view's colour image; `region`: CV_8U at its size (non-zero inside); `box`: the region's bounding box.
RefinedRegion refineRegion(const cv::Mat& bgr, const cv::Mat& region, const cv::Rect& box, const RefineOptions& options = {});

}  // namespace dm::quantify
