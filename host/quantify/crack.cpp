#include "crack.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "robust_stats.h"
#include "skeleton.h"
#include "surface_sampler.h"

namespace dm::quantify {

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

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

// The mask's edges along the normal from a skeleton point: (minus side, plus side) in px.
std::pair<double, double> maskExtent(const cv::Mat& region, const Vector2d& p, const Vector2d& n) {
  double e[2];
  for (int side = 0; side < 2; ++side) {
    const double sg = side ? 1 : -1;
    double s = 0;
    while (s < 200 && inside(region, p.x() + sg * (s + 0.25) * n.x(), p.y() + sg * (s + 0.25) * n.y())) s += 0.25;
    e[side] = s + 0.125;
  }
  return {e[0], e[1]};
}

void moments(const cv::Mat& region, CrackMeasurement& m) {
  const cv::Moments mo = cv::moments(region, true);
  if (mo.m00 <= 0) return;
  const double mu20 = mo.mu20 / mo.m00, mu02 = mo.mu02 / mo.m00, mu11 = mo.mu11 / mo.m00;
  double deg = 0.5 * std::atan2(2 * mu11, mu20 - mu02) * 180.0 / M_PI;
  m.orientationDeg = deg < 0 ? deg + 180 : deg;
  const double common = std::sqrt(4 * mu11 * mu11 + (mu20 - mu02) * (mu20 - mu02));
  const double l1 = 0.5 * (mu20 + mu02 + common), l2 = 0.5 * (mu20 + mu02 - common);
  m.eccentricity = l1 > 0 ? std::sqrt(std::max(0.0, 1 - l2 / l1)) : 0;
  cv::HuMoments(mo, m.hu);
}

// One chain's points on the surface: the plane around each (refitted every few pixels) and the point on it.
struct ChainSurface {
  std::vector<std::optional<LocalPlane>> planes;
  std::vector<std::optional<Vector3d>> points;
};
ChainSurface onSurface(const SurfaceSampler& sampler, const std::vector<Vector2d>& pts) {
  ChainSurface cs{std::vector<std::optional<LocalPlane>>(pts.size()), std::vector<std::optional<Vector3d>>(pts.size())};
  std::optional<LocalPlane> plane;
  std::size_t planeAt = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!plane || i >= planeAt + 6) {  // refit every few pixels
      plane = sampler.planeAt(pts[i]);
      planeAt = i;
    }
    cs.planes[i] = plane;
    if (plane) cs.points[i] = sampler.pointAt(pts[i], *plane);
  }
  return cs;
}

// Running median of a series along a chain (over 13 profiles).
std::vector<double> smoothOffsets(const std::vector<double>& raw) {
  std::vector<double> out(raw.size());
  const int h = 6;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    std::vector<double> w;
    for (int k = -h; k <= h; ++k) {
      const long j = static_cast<long>(i) + k;
      if (j >= 0 && j < static_cast<long>(raw.size())) w.push_back(raw[j]);
    }
    out[i] = median(w);
  }
  return out;
}

// A profile's place on a chain: where it crosses the crack, in which direction, on which local plane.
struct Track {
  std::size_t order;
  Vector2d centre, normal;
  LocalPlane plane;
  std::optional<ProfileSamples> samples;
  double maskMinus = 0, maskPlus = 0;  // the mask's edges along the normal from the centre (px)
};

// Normals across the line through the tracks' centres (a line fitted over a dozen neighbours): the mask's own
// skeleton wanders with its outline, and a profile crossing the crack at an angle sees it 1/cos wider.
void refineNormals(std::vector<Track>& tracks, int h) {
  std::vector<Vector2d> normals(tracks.size());
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    Vector2d mean = Vector2d::Zero();
    int n = 0;
    for (int k = -h; k <= h; ++k) {
      const long j = static_cast<long>(i) + k;
      if (j >= 0 && j < static_cast<long>(tracks.size())) mean += tracks[j].centre, ++n;
    }
    mean /= n;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (int k = -h; k <= h; ++k) {
      const long j = static_cast<long>(i) + k;
      if (j >= 0 && j < static_cast<long>(tracks.size())) cov += (tracks[j].centre - mean) * (tracks[j].centre - mean).transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    const Vector2d t = es.eigenvectors().col(1);
    Vector2d nrm(-t.y(), t.x());
    if (nrm.dot(tracks[i].normal) < 0) nrm = -nrm;
    normals[i] = n >= 5 ? nrm : tracks[i].normal;
  }
  for (std::size_t i = 0; i < tracks.size(); ++i) tracks[i].normal = normals[i];
}

// Samples every track along its normal and returns the crack's darkest offsets from its centre, smoothed along
// the chain (0 where they scatter). Tracks whose profile leaves the image are dropped.
std::vector<double> centreTracks(const cv::Mat& region, const LinearImage& img, std::vector<Track>& tracks) {
  std::vector<Track> kept;
  std::vector<double> raw;
  for (auto& t : tracks) {
    const auto [dm, dp] = maskExtent(region, t.centre, t.normal);
    t.maskMinus = dm, t.maskPlus = dp;
    t.samples = sampleProfile(img, t.centre, t.normal, std::max(dm, dp));
    if (!t.samples) continue;
    raw.push_back(darkestOffset(*t.samples));
    kept.push_back(std::move(t));
  }
  tracks = std::move(kept);
  // A crack's darkest points, profile after profile, stay within a pixel or so of each other; a crack too faint
  // to show leaves them scattered over the texture, and following their median would follow dark texture (and
  // take it in): there, the mask's own centre line is where to look.
  std::vector<double> smooth = smoothOffsets(raw), spread(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) spread[i] = std::abs(raw[i] - smooth[i]);
  spread = smoothOffsets(spread);
  for (std::size_t i = 0; i < raw.size(); ++i)
    if (spread[i] > 1.0) smooth[i] = 0;
  return smooth;
}

// The half-depth width as a chain's profiles (from `first` on) run; profiles too faint to show any shape keep no
// samples.
void alongChain(std::vector<ViewProfile>& ps, std::size_t first) {
  std::vector<double> w, d;
  for (std::size_t k = first; k < ps.size(); ++k) w.push_back(ps[k].profile.fwhmPx), d.push_back(ps[k].profile.deficitPx);
  w = smoothOffsets(w);
  d = smoothOffsets(d);
  for (std::size_t k = first; k < ps.size(); ++k) {
    CrackProfile& p = ps[k].profile;
    p.fwhmAlongPx = w[k - first];
    p.deficitAlongPx = d[k - first];
    if (p.fwhmAlongPx < 1.0 || !(p.deficitPx > 0)) p.s.clear(), p.v.clear();
  }
}

// Where a profile would measure a second crack too: other cracks' pixels, and this crack's own junctions.
struct Crossings {
  const cv::Mat& others;
  const std::vector<cv::Point>& junctions;
  bool hit(const Vector2d& c, const Vector2d& n, double half) const {
    for (const auto& j : junctions)
      if ((Vector2d(j.x, j.y) - c).norm() <= half + 2) return true;
    if (others.empty()) return false;
    for (double s = -half; s <= half; s += 0.5) {
      const int x = static_cast<int>(std::lround(c.x() + s * n.x())), y = static_cast<int>(std::lround(c.y() + s * n.y()));
      if (x >= 0 && y >= 0 && x < others.cols && y < others.rows && others.at<uchar>(y, x)) return true;
    }
    return false;
  }
};

// The chain's profiles: every profileStepPx along the skeleton, across the line of a dozen neighbours, measured
// over the mask's width.
void chainProfiles(const cv::Mat& region, const LinearImage& img, const SurfaceSampler& sampler,
                   const std::vector<Vector2d>& pts, const ChainSurface& cs, int chain, const CrackOptions& o,
                   const Crossings& crossings, CrackMeasurement& m) {
  std::vector<Track> tracks;
  const std::size_t step = static_cast<std::size_t>(std::max(1.0, std::round(o.profileStepPx)));
  for (std::size_t i = 0; i < pts.size(); i += step) {
    if (!cs.planes[i] || !cs.points[i]) continue;
    const std::size_t a = i >= 2 ? i - 2 : 0, b = std::min(pts.size() - 1, i + 2);
    Vector2d t = pts[b] - pts[a];
    if (t.norm() < 1e-6) continue;
    t.normalize();
    tracks.push_back({i, pts[i], Vector2d(-t.y(), t.x()), *cs.planes[i], std::nullopt});
  }
  const std::size_t first = m.profiles.size();
  // The profiles stay on the mask's centre line: moved onto each stretch's darkest line they would follow dark
  // texture as readily as the crack, and take it in (on a crack of a few tenths of a millimetre, about as much
  // as the crack itself). The crack's own line serves its half-depth width and plateau only.
  refineNormals(tracks, 6);  // across the line through a dozen neighbours: the skeleton wanders with its outline
  const std::vector<double> offsets = centreTracks(region, img, tracks);
  for (std::size_t k = 0; k < tracks.size(); ++k) {
    const Track& t = tracks[k];
    const Vector2d c = t.centre + offsets[k] * t.normal;
    const auto p = sampler.pointAt(c, t.plane), p1 = sampler.pointAt(c + t.normal, t.plane),
               p0 = sampler.pointAt(c - t.normal, t.plane);
    if (!p || !p1 || !p0) continue;
    // The window: the mask's edges, widened by the blur's reach (which also covers a mask 3 px too narrow).
    // Not the dark extent: a window drawn to darkness takes in dark texture beside a faint crack.
    const double margin = blurMarginPx();
    const double lo = -t.maskMinus - margin, hi = t.maskPlus + margin;
    if (crossings.hit(t.centre + 0.5 * (lo + hi) * t.normal, t.normal, 0.5 * (hi - lo))) continue;
    auto pr = measureAt(*t.samples, std::clamp(offsets[k], lo + 1, hi - 1), lo, hi);
    if (!pr) continue;
    pr->maskPx = t.maskMinus + t.maskPlus + 0.25;
    m.profiles.push_back({std::move(*pr), *p, (*p1 - *p0).norm() / 2, chain, t.order});
  }
  alongChain(m.profiles, first);
}

// The 95th percentile of a series averaged over ~10 mm windows within each chain.
double windowMax(const std::vector<ViewProfile>& ps, const std::vector<double>& v, double pxMm) {
  if (v.empty()) return 0;
  const int half = std::max(1, static_cast<int>(std::ceil(5.0 / (2.0 * std::max(0.05, pxMm)))));
  std::vector<double> smoothed;
  for (std::size_t i = 0; i < v.size(); ++i) {
    double sum = 0;
    int cnt = 0;
    for (std::size_t k = (i >= std::size_t(half) ? i - half : 0); k <= std::min(v.size() - 1, i + half); ++k)
      if (ps[k].chain == ps[i].chain) sum += v[k], ++cnt;
    smoothed.push_back(sum / cnt);
  }
  std::sort(smoothed.begin(), smoothed.end());
  return smoothed[static_cast<std::size_t>(0.95 * (smoothed.size() - 1))];
}

}  // namespace

void CrackOptions::check() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument("quantify." + m); };
  if (!(spurFactor >= 0) || !std::isfinite(spurFactor)) fail("spur_factor must be >= 0");
  if (!(smoothPx >= 0) || !std::isfinite(smoothPx)) fail("skeleton smoothing must be >= 0 px");
  if (!(fallbackReflectance > 0 && fallbackReflectance < 1)) fail("crack_interior_reflectance must be in (0, 1)");
  if (!(profileStepPx >= 1 && profileStepPx <= 64)) fail("profile step must be from 1 to 64 px");
  if (planeRadiusPx < 1) fail("plane radius must be >= 1 px");
}

CrackMeasurement measureCrack(const cv::Mat& region, const cv::Mat& bgr, const geom::Camera& camera,
                              std::span<const float> depth, std::span<const float> sx, std::span<const float> sy,
                              const CrackOptions& o, std::span<const iface::vec2> rays, const cv::Mat& others) {
  const std::size_t n = std::size_t(camera.width) * camera.height;
  if (region.cols != camera.width || region.rows != camera.height || region.type() != CV_8UC1 || bgr.size() != region.size() ||
      bgr.type() != CV_8UC3 || depth.size() != n || sx.size() != n || sy.size() != n)
    throw std::invalid_argument("measureCrack: region, image, depth and scale maps must match the camera's size");
  CrackMeasurement m;
  const LinearImage img(bgr, o.transfer.decodeTable());
  moments(region, m);
  const Skeleton sk = skeletonize(region, o.spurFactor);
  m.prunedSpurs = sk.prunedSpurs;
  const SurfaceSampler sampler(camera, depth, o.planeRadiusPx, rays);
  std::vector<cv::Point> junctions;
  for (std::size_t k = 0; k < sk.nodes.size(); ++k)
    if (sk.nodeDegree[k] >= 3) junctions.push_back(sk.nodes[k]);
  std::vector<std::pair<int, Vector3d>> nodePoints;  // node -> surface point
  double length = 0, lengthMap = 0;
  for (std::size_t ci = 0; ci < sk.chains.size(); ++ci) {
    const auto& chain = sk.chains[ci];
    if (chain.pixels.size() < 2) continue;
    ++m.branches;
    m.skeletonPixels += static_cast<int>(chain.pixels.size());
    const auto pts = smoothChain(chain.pixels, o.smoothPx);
    const ChainSurface cs = onSurface(sampler, pts);
    for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
      if (cs.points[i] && cs.points[i + 1]) length += (*cs.points[i + 1] - *cs.points[i]).norm();
      const Vector2d d = pts[i + 1] - pts[i];
      const int u = std::clamp(static_cast<int>(std::lround(0.5 * (pts[i].x() + pts[i + 1].x()))), 0, camera.width - 1);
      const int v = std::clamp(static_cast<int>(std::lround(0.5 * (pts[i].y() + pts[i + 1].y()))), 0, camera.height - 1);
      const float a = sx[std::size_t(v) * camera.width + u], b = sy[std::size_t(v) * camera.width + u];
      if (std::isfinite(a) && std::isfinite(b)) lengthMap += std::hypot(d.x() * a, d.y() * b);
    }
    if (chain.nodeA >= 0 && cs.points.front()) nodePoints.push_back({chain.nodeA, *cs.points.front()});
    if (chain.nodeB >= 0 && cs.points.back()) nodePoints.push_back({chain.nodeB, *cs.points.back()});
    chainProfiles(region, img, sampler, pts, cs, static_cast<int>(ci), o, Crossings{others, junctions}, m);
  }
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
  if (m.profiles.empty()) return m;
  std::vector<double> px, depths;
  for (const auto& p : m.profiles) px.push_back(p.mmPerPx), depths.push_back(p.point.z());
  m.pixelSizeMm = median(px);
  m.meanDepthMm = median(depths);
  const double depthRel = (o.depthSigmaBaseMm + o.depthSigmaRel * m.meanDepthMm) / std::max(1.0, m.meanDepthMm);
  const double scaleRel = std::hypot(0.01, depthRel);  // plane fit and calibration
  auto combine = [](std::initializer_list<double> terms) {
    double s = 0;
    for (double t : terms) s += t * t;
    return 2.0 * std::sqrt(s);
  };
  const double pxMm = m.pixelSizeMm;
  std::vector<double> wm;
  for (const auto& p : m.profiles) wm.push_back(p.profile.maskPx * p.mmPerPx);
  m.meanWidthMask.value = std::accumulate(wm.begin(), wm.end(), 0.0) / wm.size();
  m.meanWidthMask.uncertainty = combine({0.5 * pxMm, m.meanWidthMask.value * scaleRel});
  m.maxWidthMask.value = windowMax(m.profiles, wm, pxMm);
  m.maxWidthMask.uncertainty = combine({0.7 * pxMm, m.maxWidthMask.value * scaleRel});
  m.length.uncertainty = combine({length * scaleRel, 1.5 * pxMm, 0.01 * length});
  m.endToEnd.uncertainty = combine({m.endToEnd.value * scaleRel, 1.5 * pxMm});
  m.lengthScaleMap.uncertainty = combine({lengthMap * scaleRel, 1.5 * pxMm, 0.01 * lengthMap});
  return m;
}

}  // namespace dm::quantify
