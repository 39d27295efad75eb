#include "crack.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "skeleton.h"
#include "surface_sampler.h"

namespace dm::quantify {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}


// An image window at `origin` of the full image, sampled in full-image coordinates.
struct Window {
  cv::Mat img;
  cv::Point origin;
};

float bilinear(const Window& w, double xf, double yf) {
  const cv::Mat& img = w.img;
  const double x = xf - w.origin.x, y = yf - w.origin.y;
  if (x < 0 || y < 0 || x > img.cols - 1 || y > img.rows - 1) return NAN;
  const int x0 = std::min(static_cast<int>(x), img.cols - 2), y0 = std::min(static_cast<int>(y), img.rows - 2);
  const double fx = x - x0, fy = y - y0;
  const float* r0 = img.ptr<float>(y0);
  const float* r1 = img.ptr<float>(y0 + 1);
  return static_cast<float>((r0[x0] * (1 - fx) + r0[x0 + 1] * fx) * (1 - fy) + (r1[x0] * (1 - fx) + r1[x0 + 1] * fx) * fy);
}

bool inside(const cv::Mat& region, double x, double y) {
  const int xi = static_cast<int>(std::lround(x)), yi = static_cast<int>(std::lround(y));
  return xi >= 0 && yi >= 0 && xi < region.cols && yi < region.rows && region.at<uchar>(yi, xi);
}

std::vector<Vector2d> smoothChain(const std::vector<cv::Point>& px, double sigma) {
  std::vector<Vector2d> out(px.size());
  const int h = std::max(1, static_cast<int>(std::ceil(2.5 * sigma)));
  for (std::size_t i = 0; i < px.size(); ++i) {
    // Near an end the window shrinks symmetrically, so ends stay where they are.
    const int w = std::min<int>({h, static_cast<int>(i), static_cast<int>(px.size() - 1 - i)});
    Vector2d s = Vector2d::Zero();
    double ws = 0;
    for (int k = -w; k <= w; ++k) {
      const double g = std::exp(-0.5 * k * k / (sigma * sigma));
      s += g * Vector2d(px[i + k].x, px[i + k].y);
      ws += g;
    }
    out[i] = s / ws;
  }
  return out;
}

constexpr double kMaxHalfWidth = 200;  // px: a profile's walk to the mask's edge stops here

struct Profile {
  double deficitPx = 0;  // ∫ (b - I) / b ds, px
  double minRatio = 1;   // darkest 1-px average / b
  double maskPx = 0;     // mask edge-to-edge width, px
  double mmPerPx = 0;    // surface mm per pixel along the profile
  double noise = 0;      // background sigma / b (per pixel)
  std::size_t order = 0; // position along its chain (for the running median)
  int chain = 0;
};

}  // namespace

void CrackOptions::check() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument("quantify." + m); };
  if (!(spurFactor >= 0) || !std::isfinite(spurFactor)) fail("spur_factor must be >= 0");
  if (!(smoothPx >= 0) || !std::isfinite(smoothPx)) fail("skeleton smoothing must be >= 0 px");
  if (!(interiorReflectance > 0 && interiorReflectance < 1)) fail("crack_interior_reflectance must be in (0, 1)");
  if (!(gamma > 0) || !std::isfinite(gamma)) fail("gamma must be > 0");
  if (planeRadiusPx < 1) fail("plane radius must be >= 1 px");
}

CrackMeasurement measureCrack(const cv::Mat& region, const cv::Mat& bgr, const geom::Camera& camera,
                              std::span<const float> depth, std::span<const float> sx, std::span<const float> sy,
                              const CrackOptions& o, std::span<const iface::vec2> rays) {
  const std::size_t n = std::size_t(camera.width) * camera.height;
  if (region.cols != camera.width || region.rows != camera.height || region.type() != CV_8UC1 || bgr.size() != region.size() ||
      bgr.type() != CV_8UC3 || depth.size() != n || sx.size() != n || sy.size() != n)
    throw std::invalid_argument("measureCrack: region, image, depth and scale maps must match the camera's size");
  CrackMeasurement m;
  // Linear luminance, around the region only: a profile reaches at most kMaxHalfWidth + 6 px beyond the
  // skeleton, so the window is the region's box widened by more than that (the whole image where it is cut).
  constexpr int kWindowMargin = 210;
  cv::Rect roi = cv::boundingRect(region);
  roi = cv::Rect(roi.x - kWindowMargin, roi.y - kWindowMargin, roi.width + 2 * kWindowMargin, roi.height + 2 * kWindowMargin) &
        cv::Rect(0, 0, bgr.cols, bgr.rows);
  float lut[256];
  for (int v = 0; v < 256; ++v) lut[v] = static_cast<float>(std::pow(v / 255.0, o.gamma));
  Window grey{cv::Mat(roi.size(), CV_32F), roi.tl()};
  for (int y = 0; y < roi.height; ++y)
    for (int x = 0; x < roi.width; ++x) {
      const auto& p = bgr.at<cv::Vec3b>(y + roi.y, x + roi.x);
      grey.img.at<float>(y, x) = (lut[p[0]] + lut[p[1]] + lut[p[2]]) / 3.0f;
    }

  // Moments and orientation.
  const cv::Moments mo = cv::moments(region, true);
  if (mo.m00 > 0) {
    const double mu20 = mo.mu20 / mo.m00, mu02 = mo.mu02 / mo.m00, mu11 = mo.mu11 / mo.m00;
    m.orientationDeg = 0.5 * std::atan2(2 * mu11, mu20 - mu02) * 180.0 / M_PI;
    const double common = std::sqrt(4 * mu11 * mu11 + (mu20 - mu02) * (mu20 - mu02));
    const double l1 = 0.5 * (mu20 + mu02 + common), l2 = 0.5 * (mu20 + mu02 - common);
    m.eccentricity = l1 > 0 ? std::sqrt(std::max(0.0, 1 - l2 / l1)) : 0;
    cv::HuMoments(mo, m.hu);
  }

  const Skeleton sk = skeletonize(region, o.spurFactor);
  m.prunedSpurs = sk.prunedSpurs;
  const SurfaceSampler sampler(camera, depth, o.planeRadiusPx, rays);
  std::vector<Profile> profiles;
  std::vector<double> pixelSizes, depths;
  std::vector<std::pair<int, Vector3d>> nodePoints;  // node -> surface point
  double length = 0, lengthMap = 0;
  for (std::size_t ci = 0; ci < sk.chains.size(); ++ci) {
    const auto& chain = sk.chains[ci];
    if (chain.pixels.size() < 2) continue;
    ++m.branches;
    m.skeletonPixels += static_cast<int>(chain.pixels.size());
    const auto pts = smoothChain(chain.pixels, o.smoothPx);
    std::optional<LocalPlane> plane;
    std::size_t planeAt = 0;
    std::vector<std::optional<Vector3d>> surf(pts.size());
    std::vector<std::optional<LocalPlane>> planes(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (!plane || i >= planeAt + 6) {  // refit every few pixels
        plane = sampler.planeAt(pts[i]);
        planeAt = i;
      }
      planes[i] = plane;
      if (plane) surf[i] = sampler.pointAt(pts[i], *plane);
    }
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      if (surf[i] && surf[i + 1]) length += (*surf[i + 1] - *surf[i]).norm();
      const Vector2d d = pts[i + 1] - pts[i];
      const int u = std::clamp(static_cast<int>(std::lround(0.5 * (pts[i].x() + pts[i + 1].x()))), 0, camera.width - 1);
      const int v = std::clamp(static_cast<int>(std::lround(0.5 * (pts[i].y() + pts[i + 1].y()))), 0, camera.height - 1);
      const float a = sx[std::size_t(v) * camera.width + u], b = sy[std::size_t(v) * camera.width + u];
      if (std::isfinite(a) && std::isfinite(b)) lengthMap += std::hypot(d.x() * a, d.y() * b);
    }
    if (chain.nodeA >= 0 && surf.front()) nodePoints.push_back({chain.nodeA, *surf.front()});
    if (chain.nodeB >= 0 && surf.back()) nodePoints.push_back({chain.nodeB, *surf.back()});
    // Profiles across the crack every other skeleton pixel.
    for (std::size_t i = 0; i < pts.size(); i += 2) {
      if (!planes[i] || !surf[i]) continue;
      const std::size_t a = i >= 2 ? i - 2 : 0, b = std::min(pts.size() - 1, i + 2);
      Vector2d t = pts[b] - pts[a];
      if (t.norm() < 1e-6) continue;
      t.normalize();
      const Vector2d nrm(-t.y(), t.x());
      const auto p1 = sampler.pointAt(pts[i] + nrm, *planes[i]), p0 = sampler.pointAt(pts[i] - nrm, *planes[i]);
      if (!p1 || !p0) continue;
      Profile pr;
      pr.mmPerPx = (*p1 - *p0).norm() / 2;
      pr.order = i;
      pr.chain = static_cast<int>(ci);
      double dPlus = 0, dMinus = 0;
      for (int side = -1; side <= 1; side += 2) {
        double s = 0;
        while (s < kMaxHalfWidth && inside(region, pts[i].x() + side * (s + 0.25) * nrm.x(), pts[i].y() + side * (s + 0.25) * nrm.y()))
          s += 0.25;
        (side > 0 ? dPlus : dMinus) = s + 0.125 + (s == 0 ? 0.0 : 0.0);
      }
      pr.maskPx = dPlus + dMinus + 0.25;
      const double inner = std::max(dPlus, dMinus) + 1.5, outer = inner + 4;
      std::vector<double> bg;
      std::vector<std::pair<double, double>> centre;  // (s, value)
      for (double s = -outer; s <= outer + 1e-9; s += 0.25) {
        const float v = bilinear(grey, pts[i].x() + s * nrm.x(), pts[i].y() + s * nrm.y());
        if (!std::isfinite(v)) continue;
        const bool inRegion = inside(region, pts[i].x() + s * nrm.x(), pts[i].y() + s * nrm.y());
        if (std::abs(s) > inner && !inRegion) bg.push_back(v);
        else if (std::abs(s) <= inner) centre.push_back({s, v});
      }
      if (bg.size() < 12 || centre.size() < 4) continue;
      // The mean, not the median: the texture's dark pores and marks skew it, and the deficit integrates the
      // difference from the surface's expected radiance over several pixels.
      const double bgLevel = std::accumulate(bg.begin(), bg.end(), 0.0) / bg.size();
      if (!(bgLevel > 1e-4)) continue;
      std::vector<double> dev;
      const double bgMedian = median(bg);
      for (double v : bg) dev.push_back(std::abs(v - bgMedian));
      pr.noise = 1.4826 * median(dev) / bgLevel;
      double deficit = 0, darkest = 1e9;
      for (std::size_t k = 0; k < centre.size(); ++k) {
        deficit += (bgLevel - centre[k].second) * 0.25;
        if (k + 3 < centre.size()) {
          double avg = 0;
          for (int q = 0; q < 4; ++q) avg += centre[k + q].second;
          darkest = std::min(darkest, avg / 4);
        }
      }
      pr.deficitPx = deficit / bgLevel;
      pr.minRatio = darkest / bgLevel;
      profiles.push_back(pr);
      pixelSizes.push_back(pr.mmPerPx);
      depths.push_back(surf[i]->z());
    }
  }
  m.profiles = static_cast<int>(profiles.size());
  m.length.value = length;
  m.lengthScaleMap.value = lengthMap;
  // End-to-end: the farthest pair of free ends (or of any nodes when the skeleton is a loop).
  {
    std::vector<Vector3d> ends;
    std::vector<int> deg(sk.nodes.size(), 0);
    for (const auto& c : sk.chains)
      if (c.nodeA >= 0 && c.nodeB >= 0) ++deg[c.nodeA], ++deg[c.nodeB];
    for (const auto& [node, p] : nodePoints)
      if (deg[node] == 1) ends.push_back(p);
    if (ends.size() < 2)
      for (const auto& [node, p] : nodePoints) ends.push_back(p);
    double best = 0;
    for (std::size_t i = 0; i < ends.size(); ++i)
      for (std::size_t k = i + 1; k < ends.size(); ++k) best = std::max(best, (ends[i] - ends[k]).norm());
    m.endToEnd.value = best;
  }
  if (profiles.empty()) return m;
  m.pixelSizeMm = median(pixelSizes);
  m.meanDepthMm = median(depths);

  // Interior reflectance: a crack wide enough to have fully covered pixels shows it at its darkest; a thinner
  // one cannot, and the configured value is used.
  std::vector<double> wideMins;
  for (const auto& p : profiles)  // at least 3 px wide by the configured contrast: fully covered pixels
    if (p.deficitPx / (1 - o.interiorReflectance) >= 3.0) wideMins.push_back(p.minRatio);
  double rho = o.interiorReflectance, rhoSigma = 0.08;
  if (wideMins.size() >= 8) {
    rho = std::clamp(median(wideMins), 0.02, 0.8);
    rhoSigma = 0.03;
    m.reflectanceMeasured = true;
  }
  m.reflectance = rho;

  std::vector<double> w, wm;
  std::vector<double> noise;
  for (const auto& p : profiles) {
    w.push_back(p.deficitPx / (1 - rho) * p.mmPerPx);  // signed: noise averages out
    wm.push_back(p.maskPx * p.mmPerPx);
    noise.push_back(p.noise);
  }
  // Maxima of the width averaged over ~10 mm of crack (single profiles are noisy), 95th percentile: a crossing
  // crack or a junction widens a few profiles beyond this crack's own width.
  const int half = std::max(1, static_cast<int>(std::ceil(5.0 / (2.0 * std::max(0.05, m.pixelSizeMm)))));
  auto windowMax = [&](const std::vector<double>& v) {
    std::vector<double> smoothed;
    for (std::size_t i = 0; i < v.size(); ++i) {
      double sum = 0;
      int cnt = 0;
      for (std::size_t k = (i >= std::size_t(half) ? i - half : 0); k <= std::min(v.size() - 1, i + half); ++k)
        if (profiles[k].chain == profiles[i].chain) sum += v[k], ++cnt;
      smoothed.push_back(sum / cnt);
    }
    std::sort(smoothed.begin(), smoothed.end());
    return smoothed[static_cast<std::size_t>(0.95 * (smoothed.size() - 1))];
  };
  const double windowN = 2.0 * half + 1;
  const double px = m.pixelSizeMm;
  const double nProfiles = static_cast<double>(profiles.size());
  // One profile's width noise: the background noise over the ~ (mask width + 3) pixels integrated, in px.
  const double sigmaPix = median(noise);
  const double sigmaSinglePx = sigmaPix * std::sqrt(median(wm) / px + 3.0) / (1 - rho);
  const double depthRel = (o.depthSigmaBaseMm + o.depthSigmaRel * m.meanDepthMm) / std::max(1.0, m.meanDepthMm);
  const double scaleRel = std::hypot(0.01, depthRel);  // plane fit and calibration
  auto combine = [](std::initializer_list<double> terms) {
    double s = 0;
    for (double t : terms) s += t * t;
    return 2.0 * std::sqrt(s);
  };
  const double meanW = std::accumulate(w.begin(), w.end(), 0.0) / nProfiles;
  m.meanWidth.value = std::max(0.0, meanW);
  m.meanWidth.uncertainty = combine({sigmaSinglePx * px / std::sqrt(nProfiles / 2), meanW * rhoSigma / (1 - rho),
                                     meanW * scaleRel, 0.05 * px});
  m.maxWidth.value = windowMax(w);
  m.maxWidth.uncertainty = combine({2 * sigmaSinglePx * px / std::sqrt(windowN), m.maxWidth.value * rhoSigma / (1 - rho),
                                    m.maxWidth.value * scaleRel, 0.1 * px});
  m.meanWidthMask.value = std::accumulate(wm.begin(), wm.end(), 0.0) / nProfiles;
  m.meanWidthMask.uncertainty = combine({0.5 * px, m.meanWidthMask.value * scaleRel});
  m.maxWidthMask.value = windowMax(wm);
  m.maxWidthMask.uncertainty = combine({0.7 * px, m.maxWidthMask.value * scaleRel});
  m.resolutionLimitMm = std::max(2 * sigmaSinglePx, 0.1) * px;
  m.belowResolution = meanW < m.resolutionLimitMm;
  m.length.uncertainty = combine({length * scaleRel, 1.5 * px, 0.01 * length});
  m.endToEnd.uncertainty = combine({m.endToEnd.value * scaleRel, 1.5 * px});
  m.lengthScaleMap.uncertainty = combine({lengthMap * scaleRel, 1.5 * px, 0.01 * lengthMap});
  return m;
}

}  // namespace dm::quantify
