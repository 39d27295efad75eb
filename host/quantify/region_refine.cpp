#include "region_refine.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>
#include <opencv2/imgproc.hpp>

#include "mask_components.h"

namespace dm::quantify {

namespace {

cv::Mat disc(int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * r + 1, 2 * r + 1}); }

// How far apart the colours inside and outside are: the distance of their means over the pooled spread
// (Fisher's ratio on the BGR vector; 0 when either side is empty).
double separation(const cv::Mat& img, const cv::Mat& inside, const cv::Mat& outside) {
  cv::Scalar mi, si, mo, so;
  if (cv::countNonZero(inside) < 4 || cv::countNonZero(outside) < 4) return 0;
  cv::meanStdDev(img, mi, si, inside);
  cv::meanStdDev(img, mo, so, outside);
  double d2 = 0, v = 0;
  for (int k = 0; k < 3; ++k) d2 += (mi[k] - mo[k]) * (mi[k] - mo[k]), v += 0.5 * (si[k] * si[k] + so[k] * so[k]);
  return std::sqrt(d2 / std::max(v, 1e-6));
}

// The colour's local mean over `mask`: Gaussian-weighted (sigma `sigmaPx`) masked average; where the mask has
// no pixels nearby, its mean over the whole window. With `var`, also the local variance (summed over channels).
cv::Mat localMean(const cv::Mat& f32, const cv::Mat& mask, double sigmaPx, cv::Mat* var = nullptr) {
  cv::Mat w, num, den;
  mask.convertTo(w, CV_32F, 1.0 / 255);
  cv::Mat masked;
  cv::cvtColor(w, masked, cv::COLOR_GRAY2BGR);
  masked = masked.mul(f32);
  cv::GaussianBlur(masked, num, cv::Size(), sigmaPx);
  cv::GaussianBlur(w, den, cv::Size(), sigmaPx);
  const cv::Scalar global = cv::mean(f32, mask);
  cv::Mat out(f32.size(), CV_32FC3);
  for (int y = 0; y < f32.rows; ++y)
    for (int x = 0; x < f32.cols; ++x) {
      const float d = den.at<float>(y, x);
      const cv::Vec3f nn = num.at<cv::Vec3f>(y, x);
      out.at<cv::Vec3f>(y, x) = d > 1e-3f ? nn / d : cv::Vec3f(float(global[0]), float(global[1]), float(global[2]));
    }
  if (var) {
    const cv::Mat sq = localMean(f32.mul(f32), mask, sigmaPx);
    *var = cv::Mat(f32.size(), CV_32F);
    for (int y = 0; y < f32.rows; ++y)
      for (int x = 0; x < f32.cols; ++x) {
        const cv::Vec3f m = out.at<cv::Vec3f>(y, x), q = sq.at<cv::Vec3f>(y, x);
        var->at<float>(y, x) = std::max(0.0f, q[0] - m[0] * m[0]) + std::max(0.0f, q[1] - m[1] * m[1]) + std::max(0.0f, q[2] - m[2] * m[2]);
      }
  }
  return out;
}

// A mottled defect (dark pores in a paler matrix: honeycombing) has pixels on both sides of half way, so the
// per-pixel snap leaves its cut, and a cut follows its outermost dark pixels: inside its outline by a part of the
// mottling's scale, all round (honeycombs 2-7 % small per view). Its pixels are not each inside or outside by
// their colour, but on average they are: a pixel's colour projected between the defect's mean (at a distance d
// from the cut's boundary in [-reach, -reach/2]) and the surface's ([reach/2, reach]) is, in expectation, 1 inside
// the defect and 0 outside, pore or matrix. The region's area is the cut's plus the sum of those projections over
// the pixels within reach/2 of the boundary, less the cut's own there (1 inside, 0 outside); the region is the
// level of the smoothed outline below that holds that area. The distances are from the cut's outline smoothed
// (blurred by a third of `reach`, at half): the cut's own outline follows single pixels by their colour, so a
// pale pixel just outside it would be pale because the cut left it out, and the shares there would say the
// defect stops at the cut. A band round even the smoothed cut holds a few more pores than the defect does (the cut
// ran past them and the smoothing follows it a little): at 4K, where a pore is some 16 px, this comes 1-4 % over.
// Nothing where the two means do not stand apart by half of `minSeparation` of the band's spread.
void snapMottled(const cv::Mat& f32, cv::Mat& fg, int reach, double minSeparation) {
  cv::Mat smooth;
  fg.convertTo(smooth, CV_32F, 1.0 / 255);
  cv::GaussianBlur(smooth, smooth, cv::Size(), reach / 3.0);
  const cv::Mat outline = smooth >= 0.5f;  // the smoothed cut (fg stays the cut until the end)
  cv::Mat dIn, dOut;
  cv::distanceTransform(outline, dIn, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::distanceTransform(~outline, dOut, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::Mat signedD(fg.size(), CV_32F);  // at the pixel's centre, negative inside
  for (int y = 0; y < fg.rows; ++y)
    for (int x = 0; x < fg.cols; ++x)
      signedD.at<float>(y, x) = outline.at<uchar>(y, x) ? 0.5f - dIn.at<float>(y, x) : dOut.at<float>(y, x) - 0.5f;
  // Over the band |d| < reach: the colours' sum and squares (for the spread); the defect's mean from d < -reach/2,
  // the surface's from d >= reach/2; and the pixels within reach/2, whose shares are summed.
  cv::Vec3d in(0, 0, 0), out(0, 0, 0), sum(0, 0, 0), sq(0, 0, 0), near(0, 0, 0);
  double nIn = 0, nOut = 0, nBand = 0, nNear = 0, nNearInside = 0;
  for (int y = 0; y < fg.rows; ++y)
    for (int x = 0; x < fg.cols; ++x) {
      const float d = signedD.at<float>(y, x);
      if (d < -reach || d >= reach) continue;
      const cv::Vec3d c(f32.at<cv::Vec3f>(y, x));
      sum += c, sq += c.mul(c), ++nBand;
      if (d < -0.5 * reach) in += c, ++nIn;
      else if (d >= 0.5 * reach) out += c, ++nOut;
      else near += c, ++nNear, nNearInside += d < 0;
    }
  if (nIn < 16 || nOut < 16) return;
  in /= nIn, out /= nOut;
  const cv::Vec3d dir = in - out, mean = sum / nBand;
  const double dd = dir.dot(dir);
  double spread = 0;  // the band's variance, summed over the channels
  for (int k = 0; k < 3; ++k) spread += std::max(0.0, sq[k] / nBand - mean[k] * mean[k]);
  if (dd < 1e-6 || dd < 0.25 * minSeparation * minSeparation * spread) return;
  // The shares summed over the pixels within reach/2, less the smoothed cut's own there.
  const double area = cv::countNonZero(outline) + (near - nNear * out).dot(dir) / dd - nNearInside;
  // The level of the smoothed outline that holds `area` pixels: it falls off across the outline continuously, so
  // any area between its extremes is one level (whole rings of the signed distance would step by a perimeter).
  std::vector<float> levels(smooth.begin<float>(), smooth.end<float>());
  const std::size_t target = static_cast<std::size_t>(std::clamp(std::lround(area), 1l, static_cast<long>(levels.size())));
  std::nth_element(levels.begin(), levels.begin() + (target - 1), levels.end(), std::greater<float>());
  fg = smooth >= std::max(levels[target - 1], 1e-3f);
}

// The cut's boundary placed where the image's colour is half way between the defect's and the surface's (their
// local means just inside and just outside the cut): a graph cut resolves a blurred edge's mixed pixels toward
// the side it started from, a pixel or so, which is several per cent of a small region's area. Pixels within
// `zonePx` of the cut's boundary are in when their colour projects past half way from the outside mean to the
// inside, where the two means stand apart by at least `minSeparation` of their local spread (a textured or
// mottled defect's pixels straddle half way and would be thrown out: there the cut stands, and where most of the
// boundary does so on a defect that varies within far more than the surface, snapMottled places it).
// And the mask's pixels the cut left out further from its boundary (a graph cut's preference for short
// boundaries cuts off thin tails, and a strong line across a defect, a joint, can cut it in two) come back when
// they are unlike the surface outside the mask: their 5 x 5 mean further than `minSeparation` of the surface's
// local spread from its local mean (a defect paler towards one end is still unlike the concrete around it).
void snapBoundary(const cv::Mat& bgr, cv::Mat& fg, const cv::Mat& mask, int zonePx, double minSeparation,
                  double mottledSeparation) {
  cv::Mat f32, inner, outer, ring;
  bgr.convertTo(f32, CV_32FC3);
  cv::erode(fg, inner, disc(zonePx));
  cv::dilate(fg, outer, disc(zonePx));
  cv::dilate(fg, ring, disc(3 * zonePx));
  ring &= ~outer;
  if (cv::countNonZero(inner) < 4 || cv::countNonZero(ring) < 4) return;
  const cv::Mat near = outer & ~inner, leftOut = mask & ~fg & ~near;
  const double sigma = 4.0 * zonePx;
  cv::Mat vIn, vOut;
  const cv::Mat mIn = localMean(f32, inner, sigma, &vIn), mOut = localMean(f32, ring, sigma, &vOut);
  // The surface for the mask's left-out pixels: outside both the mask and the cut (the ring above can hold the
  // very pixels in question).
  // Judged on the colour averaged over 5 x 5 pixels (and the surface's spread in that average): one pixel's noise
  // is too large a doubt for a tail of moderate contrast.
  cv::Mat f5, vBg;
  cv::blur(f32, f5, {5, 5});
  const cv::Mat bg = ~mask & ~outer;
  const cv::Mat mBg = cv::countNonZero(bg) >= 4 ? localMean(f5, bg, 2 * sigma, &vBg) : mOut;
  if (vBg.empty()) vBg = vOut;
  const float sep2 = static_cast<float>(minSeparation * minSeparation);
  const cv::Mat before = fg.clone();
  int nearPx = 0, straddling = 0;
  double varIn = 0, varOut = 0;
  for (int y = 0; y < fg.rows; ++y) {
    const uchar* nz = near.ptr<uchar>(y);
    const uchar* lo = leftOut.ptr<uchar>(y);
    uchar* f = fg.ptr<uchar>(y);
    for (int x = 0; x < fg.cols; ++x) {
      if (!nz[x] && !lo[x]) continue;
      const cv::Vec3f c = f32.at<cv::Vec3f>(y, x), out = mOut.at<cv::Vec3f>(y, x);
      if (lo[x]) {
        const cv::Vec3f e = f5.at<cv::Vec3f>(y, x) - mBg.at<cv::Vec3f>(y, x);
        if (e.dot(e) > sep2 * vBg.at<float>(y, x)) f[x] = 255;
        continue;
      }
      const cv::Vec3f d = mIn.at<cv::Vec3f>(y, x) - out;
      const float dd = d.dot(d);
      ++nearPx;
      varIn += vIn.at<float>(y, x), varOut += vOut.at<float>(y, x);
      if (dd < 1e-3f || dd < sep2 * 0.5f * (vIn.at<float>(y, x) + vOut.at<float>(y, x))) {
        straddling += dd >= 1e-3f;
        continue;
      }
      f[x] = (c - out).dot(d) / dd >= 0.5f ? 255 : 0;
    }
  }
  // What came back must join the cut (a lone pixel of noise in the mask's margin does not).
  fg = componentsTouching(fg, before);
  // Most of the boundary's pixels straddle half way, and the defect's own colours spread over four times the
  // surface's variance (twice its standard deviation): a mottled defect (snapMottled). A defect merely faint
  // against the texture straddles too, but its inside varies no more than the concrete does.
  if (2 * straddling > nearPx && varIn > 4 * varOut) snapMottled(f32, fg, 6 * zonePx, mottledSeparation);
}

// How sharply a region's outline separates the image: the colours in a band `k` px wide just inside it against
// those just outside it (separation above).
double edgeSeparation(const cv::Mat& bgr, const cv::Mat& region, int k) {
  cv::Mat in, out;
  cv::erode(region, in, disc(k), {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
  cv::dilate(region, out, disc(k));
  return separation(bgr, region & ~in, out & ~region);
}

// Whether the cut presses on a limit of the band: the share of the pixels just inside the outer limit that are
// in the cut, or of those just outside the core that are out of it. Where that is large the image says the mask
// is off by more than the band.
double pressedOuter(const cv::Mat& outer, const cv::Mat& fg) {
  cv::Mat eroded;
  cv::erode(outer, eroded, disc(1), {-1, -1}, 1, cv::BORDER_CONSTANT, 0);
  const cv::Mat edge = outer & ~eroded;
  const int n = cv::countNonZero(edge);
  return n ? static_cast<double>(cv::countNonZero(edge & fg)) / n : 0;
}
double pressedCore(const cv::Mat& core, const cv::Mat& fg) {
  cv::Mat grown;
  cv::dilate(core, grown, disc(1));
  const cv::Mat edge = grown & ~core;
  const int n = cv::countNonZero(edge);
  return n ? static_cast<double>(cv::countNonZero(edge & ~fg)) / n : 0;
}

struct Cut {
  cv::Mat fg, core;  // the cut and the mask's core, at the window's working scale
  bool hasCore = false, failed = false, pressing = false;
};

// One GrabCut of the mask with a band of `b` working pixels. `fromCore`: the mask's margin (inside it, outside its
// core) starts as probably background, so the defect's colour model is fitted to the core alone.
Cut cutWithBand(const cv::Mat& img, const cv::Mat& m, int b, int iterations, bool fromCore) {
  Cut c;
  cv::Mat outer;
  cv::dilate(m, outer, disc(b));
  cv::erode(m, c.core, disc(b));
  c.hasCore = cv::countNonZero(c.core) > 0;
  cv::Mat gc(img.size(), CV_8U, cv::Scalar(cv::GC_BGD));
  gc.setTo(cv::GC_PR_BGD, outer);
  if (!(fromCore && c.hasCore)) gc.setTo(cv::GC_PR_FGD, m);
  if (c.hasCore) gc.setTo(cv::GC_FGD, c.core);
  if (cv::countNonZero(gc == cv::GC_BGD) < 16) return c.failed = true, c;
  cv::Mat bgModel, fgModel;
  // GrabCut seeds its colour models by k-means from OpenCV's (thread-local) random generator: seeded here, so a
  // run repeats exactly whatever ran before on this thread.
  cv::theRNG().state = 0x9e3779b97f4a7c15ULL;
  try {
    cv::grabCut(img, gc, cv::Rect(), bgModel, fgModel, iterations, cv::GC_INIT_WITH_MASK);
  } catch (const cv::Exception&) {
    return c.failed = true, c;  // e.g. a colour model that cannot be fitted (too few distinct pixels)
  }
  c.fg = (gc == cv::GC_FGD) | (gc == cv::GC_PR_FGD);
  c.pressing = (c.hasCore && pressedCore(c.core, c.fg) > 0.3) || pressedOuter(outer, c.fg) > 0.3;
  return c;
}

// Where a region is refined: the region and three of the widest bands around it, clipped to the image, and that
// window downscaled to at most maxSidePx for the colour models and the cut.
struct Window {
  cv::Rect rect;        // in the image
  double scale = 1;     // the working scale (at most 1)
  cv::Mat img, mask;    // at the working scale (mask: 255 inside)
  cv::Mat bgr, maskFull;  // at full scale: the image's window and the region there (255 inside)
};
Window windowOf(const cv::Mat& bgr, const cv::Mat& region, const cv::Rect& box, int band0, const RefineOptions& o) {
  Window w;
  const int widest = band0 << o.bandWidenings;
  w.rect = cv::Rect(box.x - 3 * widest, box.y - 3 * widest, box.width + 6 * widest, box.height + 6 * widest) &
           cv::Rect(0, 0, bgr.cols, bgr.rows);
  w.scale = std::min(1.0, static_cast<double>(o.maxSidePx) / std::max(w.rect.width, w.rect.height));
  w.bgr = bgr(w.rect);
  w.maskFull = region(w.rect) > 0;
  if (w.scale < 1) {
    cv::resize(w.bgr, w.img, cv::Size(), w.scale, w.scale, cv::INTER_AREA);
    cv::resize(region(w.rect), w.mask, w.img.size(), 0, 0, cv::INTER_NEAREST);
  } else {
    w.img = w.bgr.clone();
    w.mask = region(w.rect);
  }
  w.mask = w.mask > 0;
  return w;
}

// One cut, its colour models seeded from the whole mask or from its core alone (cutWithBand), at full scale with its
// boundary snapped; `full` empty, with `reason`, when it stands on nothing.
struct Attempt {
  cv::Mat full;
  std::string reason;
  bool hasCore = false;
};
Attempt cutAndSnap(const Window& w, int band0, const RefineOptions& o, bool fromCore) {
  Attempt a;
  const double s = w.scale;
  // The band widened (doubled, at most bandWidenings times) while the cut presses on the core or the outer limit.
  Cut cut;
  for (int k = 0, band = band0; k <= o.bandWidenings; ++k, band *= 2) {
    cut = cutWithBand(w.img, w.mask, std::max(1, static_cast<int>(std::lround(band * s))), o.iterations, fromCore);
    if (cut.failed) return a.reason = "cut failed", a;
    if (!cut.pressing) break;
  }
  a.hasCore = cut.hasCore;
  // The cut's components joined to the mask: a look-alike patch beyond the band is not this defect.
  const cv::Mat fg = componentsTouching(cut.fg, w.mask);
  // The cut must stand on a difference the image shows: its inside against the band just outside it.
  cv::Mat ring;
  cv::dilate(fg, ring, disc(std::max(1, static_cast<int>(std::lround(band0 * s)))));
  ring &= ~fg;
  if (separation(w.img, fg, ring) < o.minSeparation) return a.reason = "no contrast", a;
  if (s < 1) {
    cv::resize(fg, a.full, w.rect.size(), 0, 0, cv::INTER_LINEAR);
    a.full = a.full >= 128;
  } else {
    a.full = fg.clone();
  }
  snapBoundary(w.bgr, a.full, w.maskFull, std::max(2, static_cast<int>(std::ceil(1.5 / s))), o.snapSeparation, o.minSeparation);
  return a;
}

}  // namespace

RefinedRegion refineRegion(const cv::Mat& bgr, const cv::Mat& region, const cv::Rect& box, const RefineOptions& o) {
  RefinedRegion out;
  out.mask = region;
  out.maskPixels = cv::countNonZero(region(box & cv::Rect(0, 0, region.cols, region.rows)));
  if (!o.enabled) return out.reason = "off", out;
  if (bgr.empty() || bgr.size() != region.size() || bgr.type() != CV_8UC3) return out.reason = "no colour image", out;
  if (out.maskPixels < 16) return out.reason = "too small", out;
  const int band0 = std::max(o.minBandPx, static_cast<int>(std::lround(o.bandFraction * bgr.cols)));
  out.bandPx = band0;
  const Window w = windowOf(bgr, region, box, band0, o);
  const int k = std::max(2, band0 / 2);
  // Seeded from the whole mask, GrabCut keeps a mask a few pixels too wide where the margin's colour gets a
  // component of the defect's model; seeded from the core, it can trim a mask too narrow. Where the first stands
  // on a difference the image shows, the second is cut too, and the outline that separates the image better is
  // the one kept.
  Attempt cut = cutAndSnap(w, band0, o, false);
  if (cut.full.empty()) return out.reason = cut.reason, out;
  double sep = edgeSeparation(w.bgr, cut.full, k);
  if (cut.hasCore) {
    Attempt fromCore = cutAndSnap(w, band0, o, true);
    if (fromCore.hasCore && !fromCore.full.empty())
      if (const double sc = edgeSeparation(w.bgr, fromCore.full, k); sc > sep) cut = std::move(fromCore), sep = sc;
  }
  out.refinedPixels = cv::countNonZero(cut.full);
  // The mask stands where its own outline already sits on the edge the image shows as well as the cut's does (an
  // exact mask is not moved by a pixel's doubt).
  if (sep < o.preferCut * edgeSeparation(w.bgr, w.maskFull, k))
    return out.confirmed = true, out.reason = "mask on the edge", out;
  const double ratio = static_cast<double>(out.refinedPixels) / out.maskPixels;
  if (ratio < o.minRatio || ratio > o.maxRatio) return out.reason = "cut implausible", out;
  cv::Mat refined = cv::Mat::zeros(region.size(), CV_8U);
  cut.full.copyTo(refined(w.rect));
  out.mask = refined;
  out.refined = true;
  return out;
}

}  // namespace dm::quantify
