#include "mask_margin.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>

#include "robust_stats.h"

namespace dm::quantify {

namespace {

constexpr int kBins = static_cast<int>(MarginProfile::kMaxPx * MarginProfile::kBinsPerPx) + MarginProfile::kBinsPerPx;

// Adds each non-zero pixel of `region` within `roi` to `hist` by its distance (binned), or to `deep` beyond it.
void addDistances(const cv::Mat& dist, const cv::Mat& region, const cv::Rect& roi, std::vector<std::uint32_t>& hist,
                  std::uint64_t* deep) {
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const float* d = dist.ptr<float>(y);
    const uchar* r = region.ptr<uchar>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      if (!r[x]) continue;
      const int b = static_cast<int>(d[x] * MarginProfile::kBinsPerPx);
      if (b < kBins) ++hist[b];
      else if (deep) ++*deep;
    }
  }
}

}  // namespace

MarginProfile::MarginProfile(const cv::Mat& mask, const cv::Rect& box) : inside_(kBins, 0), outside_(kBins, 0) {
  const int pad = static_cast<int>(kMaxPx) + 2;
  const cv::Rect want(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad);
  const cv::Rect inImage = want & cv::Rect(0, 0, mask.cols, mask.rows);
  cv::Mat win;
  // Beyond the image the mask goes on as at its edge; beyond the padded box it is empty (the box holds it all).
  cv::copyMakeBorder(mask(inImage), win, inImage.y - want.y, want.y + want.height - inImage.y - inImage.height,
                     inImage.x - want.x, want.x + want.width - inImage.x - inImage.width, cv::BORDER_REPLICATE);
  cv::Mat in = win != 0, out = win == 0;
  // Only the pixels the image holds are counted; the padding outside the image only keeps its edge off the outline.
  const cv::Rect roi(inImage.x - want.x, inImage.y - want.y, inImage.width, inImage.height);
  cv::Mat dIn, dOut;
  cv::distanceTransform(in, dIn, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::distanceTransform(out, dOut, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  addDistances(dIn, in, roi, inside_, &deep_);
  addDistances(dOut, out, roi, outside_, nullptr);
  pixels_ = cv::countNonZero(in(roi));
}

double MarginProfile::pixelsAt(double o) const {
  if (pixels_ == 0) return 0;
  // A pixel at distance d from the nearest pixel across the outline has its own outline half a pixel nearer: it is
  // inside the eroded outline by clamp(d - o, 0, 1), and an outside one joins the dilated outline by
  // clamp(-o - d + 1, 0, 1) (both exact at whole offsets).
  double n = static_cast<double>(deep_);
  for (int b = 0; b < kBins; ++b) {
    const double d = (b + 0.5) / kBinsPerPx;
    if (inside_[b]) n += inside_[b] * std::clamp(d - o, 0.0, 1.0);
    if (outside_[b] && o < 0) n += outside_[b] * std::clamp(-o - d + 1, 0.0, 1.0);
  }
  return n;
}

std::optional<double> MarginProfile::offsetFor(double pixels) const {
  if (pixels_ == 0 || pixels < pixelsAt(kMaxPx) || pixels > pixelsAt(-kMaxPx)) return std::nullopt;
  double lo = -kMaxPx, hi = kMaxPx;  // pixelsAt falls from lo to hi
  for (int it = 0; it < 40; ++it) {
    const double mid = 0.5 * (lo + hi);
    (pixelsAt(mid) > pixels ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

MaskMargin calibrateMargin(const std::vector<MarginSample>& samples) {
  MaskMargin m;
  std::set<int> defects;
  std::vector<double> off;
  for (const auto& s : samples) defects.insert(s.defect), off.push_back(s.offsetPx);
  m.views = static_cast<int>(off.size());
  m.defects = static_cast<int>(defects.size());
  if (m.views < MaskMargin::kMinViews || m.defects < MaskMargin::kMinDefects) return m;
  m.px = median(off);
  std::vector<double> dev;
  for (double o : off) dev.push_back(std::abs(o - m.px));
  m.spreadPx = std::max(1.4826 * median(dev), MaskMargin::kMinSpreadPx);
  m.calibrated = true;
  return m;
}

}  // namespace dm::quantify
