// The detector's mask margin, measured on the run's own images. A segmentation model draws its masks a few pixels
// wide of (or short of) a defect's outline, by about the same amount everywhere (its input scale, its dilation);
// where the image shows the defect apart from the surface, region_refine.h puts the boundary where the image says,
// and how far that moved the mask is the margin. Where the image cannot (no contrast, an implausible cut), the mask
// is all there is: it is eroded (or dilated) by the margin the run's refined views agree on, instead of measured as
// drawn, and its uncertainty is the views' spread of that margin all round its outline.
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace dm::quantify {

// How far each pixel of a mask, and of its surroundings, lies from its outline: enough to say how many pixels the
// mask would hold eroded or dilated by any offset up to kMaxPx, to a fraction of a pixel.
class MarginProfile {
 public:
  static constexpr int kBinsPerPx = 8;
  static constexpr double kMaxPx = 24;
  MarginProfile() = default;
  // `mask`: CV_8U, non-zero inside; `box`: its bounding box. Pixels on the image border are not on the outline
  // (the mask goes on past the image there): the distances are taken as if the image went on, repeating its edge.
  MarginProfile(const cv::Mat& mask, const cv::Rect& box);
  int pixels() const { return pixels_; }
  // The pixels the mask holds eroded by offsetPx (> 0) or dilated by -offsetPx (< 0); continuous and monotonic in
  // the offset: a pixel counts by how much of it lies inside the moved outline (linear over one pixel).
  double pixelsAt(double offsetPx) const;
  // The offset that leaves the mask `pixels` pixels, within +-kMaxPx; nullopt beyond.
  std::optional<double> offsetFor(double pixels) const;

 private:
  int pixels_ = 0;
  std::uint64_t deep_ = 0;               // inside pixels farther than kMaxPx from the outline
  std::vector<std::uint32_t> inside_;    // inside pixels by distance to the nearest outside pixel (>= 1 px)
  std::vector<std::uint32_t> outside_;   // outside pixels by distance to the nearest inside pixel (>= 1 px)
};

struct MaskMargin {
  bool calibrated = false;
  double px = 0;        // median offset the refined views moved their masks by (> 0: the masks were too wide)
  double spreadPx = 0;  // the views' spread of it (1.4826 MAD), at least kMinSpreadPx
  int views = 0, defects = 0;
  static constexpr double kMinSpreadPx = 0.5;
  static constexpr int kMinViews = 3, kMinDefects = 2;
};

// One view's evidence: the defect it is of, and the offset that turns its mask into the region the image showed
// (0 where the image confirmed the mask as drawn).
struct MarginSample {
  int defect = 0;
  double offsetPx = 0;
};
// The run's margin: calibrated from kMinViews samples of kMinDefects defects or more.
MaskMargin calibrateMargin(const std::vector<MarginSample>& samples);

}  // namespace dm::quantify
