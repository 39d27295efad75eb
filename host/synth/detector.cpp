#include "detector.h"

#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "texture.h"

namespace dm::synth {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Classes a model confuses each class with (paper 000's nine classes).
const std::vector<int> kConfusable[9] = {{5, 7}, {7, 2}, {3, 5, 1}, {2}, {2, 5}, {2, 0}, {8}, {1}, {6}};

double seededUnit(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  return unitHash(static_cast<std::int64_t>(a), static_cast<std::int64_t>(b),
                  static_cast<std::uint32_t>(seed ^ (seed >> 29)));
}

// Sample points of a defect on its surface (mm): every ~5 mm along a crack, a grid inside an area defect.
std::vector<Vector2d> samplePoints(const Defect& d) {
  std::vector<Vector2d> out;
  if (d.isCrack()) {
    for (std::size_t i = 0; i + 1 < d.points.size(); ++i) {
      const Vector2d seg = d.points[i + 1] - d.points[i];
      const int k = std::max(1, static_cast<int>(seg.norm() / 5));
      for (int j = 0; j < k; ++j) out.push_back(d.points[i] + seg * (static_cast<double>(j) / k));
    }
    out.push_back(d.points.back());
    return out;
  }
  const Vector2d size = d.hi - d.lo;
  const double step = std::max(1.0, std::sqrt(size.x() * size.y() / 400));
  for (double t = d.lo.y() + step / 2; t < d.hi.y(); t += step)
    for (double s = d.lo.x() + step / 2; s < d.hi.x(); s += step)
      if (d.contains(Vector2d(s, t))) out.emplace_back(s, t);
  if (out.empty()) out.push_back(0.5 * (d.lo + d.hi));
  return out;
}

// Where a surface point lands in the image, when nothing hides it there.
std::optional<cv::Point2f> visibleAt(const World& w, const geom::Camera& cam, const geom::Pose& pose, const RgbFrame& f,
                                     int surface, const Vector2d& st) {
  const Vector3d pc = pose.apply(w.scene.surfaces[surface].point(st.x(), st.y()));
  const auto px = cam.project(pc);
  if (!px || !cam.inside(*px)) return std::nullopt;
  const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
  if (u < 0 || v < 0 || u >= cam.width || v >= cam.height) return std::nullopt;
  const float z = f.zbuf.at<float>(v, u);
  if (z <= 0 || std::abs(z - pc.z()) > 4 + 0.01 * pc.z()) return std::nullopt;  // hidden or off the surface
  return cv::Point2f(static_cast<float>(px->x()), static_cast<float>(px->y()));
}

// Binary mask at the model's scale -> jittered, simplified polygons in full-resolution pixels.
std::vector<std::vector<cv::Point2f>> polygonsFrom(cv::Mat mask, double scale, const DetectorOptions& o,
                                                   std::mt19937_64& rng) {
  // Dilated (a model's masks are wider than thin defects), or eroded for a negative radius (a model that
  // under-segments; an erosion can leave nothing of a defect thinner than twice the radius: no detection then).
  const int r = static_cast<int>(std::ceil(std::abs(o.dilatePx)));
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  if (r > 0 && o.dilatePx > 0) cv::dilate(mask, mask, disc);
  if (r > 0 && o.dilatePx < 0) cv::erode(mask, mask, disc);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::normal_distribution<double> n(0, o.jitterPx);
  std::vector<std::vector<cv::Point2f>> out;
  for (const auto& c : contours) {
    if (c.size() < 3) continue;
    std::vector<cv::Point2f> jittered;
    double jx = 0, jy = 0;
    for (const auto& p : c) {  // smoothed random offsets: a wobbly, not a noisy, boundary
      jx = 0.7 * jx + 0.3 * n(rng);
      jy = 0.7 * jy + 0.3 * n(rng);
      jittered.emplace_back(static_cast<float>(p.x + jx), static_cast<float>(p.y + jy));
    }
    std::vector<cv::Point2f> simple;
    cv::approxPolyDP(jittered, simple, 0.7, true);
    if (simple.size() < 3) continue;
    for (auto& p : simple)
      p = cv::Point2f(static_cast<float>((p.x + 0.5) / scale - 0.5), static_cast<float>((p.y + 0.5) / scale - 0.5));
    out.push_back(std::move(simple));
  }
  return out;
}

// Fills a projected surface shape (mm outline) at the model's scale; empty when it is not in view.
cv::Mat shapeMask(const World& w, const geom::Camera& cam, const geom::Pose& pose, int surface,
                  const std::vector<Vector2d>& outline, cv::Size size, double scale) {
  std::vector<cv::Point> pts;
  for (const auto& st : outline) {
    const auto px = cam.project(pose.apply(w.scene.surfaces[surface].point(st.x(), st.y())));
    if (!px) return {};
    pts.emplace_back(static_cast<int>(std::lround((px->x() + 0.5) * scale - 0.5)),
                     static_cast<int>(std::lround((px->y() + 0.5) * scale - 0.5)));
  }
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{pts}, 255);
  return m;
}

}  // namespace

namespace {

// One image's simulation: its random stream (drawn in a fixed order: the defects, the distractors, the random
// false positives), the model's input scale, and what it has detected so far.
struct ImageSimulation {
  const World& w;
  const geom::Camera& cam;
  const geom::Pose& pose;
  const RgbFrame& f;
  const DetectorOptions& o;
  std::uint64_t seed;
  DetectionLog& L;
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> u01{0, 1};
  double scale;
  cv::Size small;
  std::vector<Detection> out;

  ImageSimulation(const World& w_, const geom::Camera& cam_, const geom::Pose& pose_, const RgbFrame& f_,
                  const DetectorOptions& o_, std::uint64_t seed_, int frameIndex, DetectionLog& log)
      : w(w_), cam(cam_), pose(pose_), f(f_), o(o_), seed(seed_), L(log),
        rng(seed_ * 0x9E3779B97F4A7C15ull + static_cast<std::uint64_t>(frameIndex) * 0xD1B54A32D192ED03ull + 0xDE7EC7),
        scale(static_cast<double>(o_.inputSize) / cam_.width),
        small(o_.inputSize, std::max(1, static_cast<int>(std::lround(cam_.height * scale)))) {}

  int confuse(int cls) {
    if (u01(rng) >= o.confusion) return cls;
    const auto& alt = kConfusable[cls];
    return alt[static_cast<std::size_t>(u01(rng) * alt.size()) % alt.size()];
  }

  // Each visible ground-truth defect, detected with a probability from its apparent size, the viewing angle and
  // how much of it is in view; its mask from its rendered pixels, its class perhaps confused.
  void defects() {
    for (const Defect& d : w.defects) {
      const auto pts = samplePoints(d);
      int visible = 0;
      double lengthPx = 0;
      std::optional<cv::Point2f> prev;
      for (const auto& st : pts) {
        const auto at = visibleAt(w, cam, pose, f, d.surface, st);
        if (at) {
          ++visible;
          if (prev) lengthPx += std::hypot(at->x - prev->x, at->y - prev->y);
        }
        prev = at;
      }
      const double fraction = static_cast<double>(visible) / pts.size();
      if (visible == 0 || fraction < o.minVisible) continue;
      const cv::Mat full = f.instance == static_cast<std::uint16_t>(d.id + 1);
      const int pixels = cv::countNonZero(full);
      if (pixels == 0) continue;
      L.observed.push_back(d.id);
      if (seededUnit(seed, 0xB11D, static_cast<std::uint64_t>(d.id)) < o.systematicMiss) continue;  // a blind spot
      const double sizePx = (d.isCrack() ? lengthPx : std::sqrt(static_cast<double>(pixels))) * scale;
      const Vector3d centre = w.scene.surfaces[d.surface].point(0.5 * (d.lo.x() + d.hi.x()), 0.5 * (d.lo.y() + d.hi.y()));
      const double cosView = std::abs((centre - pose.center()).normalized().dot(w.scene.surfaces[d.surface].normal()));
      const double p = o.detectProb * sizePx * sizePx / (sizePx * sizePx + o.sizeHalfPx * o.sizeHalfPx) *
                       std::pow(cosView, o.angleExponent) * std::min(1.0, fraction / 0.5);
      if (u01(rng) >= p) continue;
      cv::Mat mask;
      cv::resize(full, mask, small, 0, 0, cv::INTER_AREA);
      mask = mask > 0;
      Detection det;
      det.cls = confuse(d.cls);
      det.confidence = std::min(0.99, 0.3 + 0.65 * p * (0.8 + 0.2 * u01(rng)));
      det.polygons = polygonsFrom(mask, scale, o, rng);
      det.truth = d.id;
      if (!det.polygons.empty()) {
        out.push_back(std::move(det));
        L.detected.push_back(d.id);
      }
    }
  }

  // The stains, joints and tie holes in view, each firing with the distractor rate as a look-alike class.
  void distractors() {
    const auto& all = w.texture.distractors();
    for (std::size_t di = 0; di < all.size(); ++di) {
      const Distractor& dis = all[di];
      const Vector2d centre = dis.kind == Distractor::Joint ? 0.5 * (dis.a + dis.b) : dis.a;
      if (!visibleAt(w, cam, pose, f, dis.surface, centre)) continue;
      L.distractorsSeen.push_back(static_cast<int>(di));
      if (u01(rng) >= o.distractorRate) continue;
      std::vector<Vector2d> outline;
      int cls = 0;
      if (dis.kind == Distractor::Joint) {  // a stretch of the joint, read as a crack
        const Vector2d dir = (dis.b - dis.a).normalized(), nrm(-dir.y(), dir.x());
        const double len = 120 + 200 * u01(rng), along = u01(rng) * std::max(0.0, (dis.b - dis.a).norm() - len);
        const Vector2d a = dis.a + along * dir, b = a + len * dir;
        outline = {a - 2 * nrm, b - 2 * nrm, b + 2 * nrm, a + 2 * nrm};
        cls = 0;
      } else {
        const int k = 28;
        const double ca = std::cos(dis.angle), sa = std::sin(dis.angle);
        const double shrink = dis.kind == Distractor::Stain ? 0.5 + 0.3 * u01(rng) : 1.3;
        for (int i = 0; i < k; ++i) {
          const double th = 2 * M_PI * i / k;
          const Vector2d e(dis.b.x() * shrink * std::cos(th), dis.b.y() * shrink * std::sin(th));
          outline.push_back(dis.a + Vector2d(ca * e.x() - sa * e.y(), sa * e.x() + ca * e.y()));
        }
        static const int stainClasses[4] = {6, 8, 2, 1};
        static const int holeClasses[2] = {2, 5};
        cls = dis.kind == Distractor::Stain ? stainClasses[static_cast<int>(u01(rng) * 4) % 4]
                                            : holeClasses[static_cast<int>(u01(rng) * 2) % 2];
      }
      cv::Mat mask = shapeMask(w, cam, pose, dis.surface, outline, small, scale);
      if (mask.empty() || cv::countNonZero(mask) == 0) continue;
      Detection det;
      det.cls = cls;
      det.confidence = 0.25 + 0.45 * u01(rng);
      det.polygons = polygonsFrom(mask, scale, o, rng);
      if (!det.polygons.empty()) {
        out.push_back(std::move(det));
        L.distractorsFired.push_back(static_cast<int>(di));
      }
    }
  }

  // Random false positives on the surface: short strokes read as cracks, blobs as area defects.
  void randomFalsePositives() {
    std::poisson_distribution<int> fpCount(o.randomFpPerImage);
    for (int i = fpCount(rng); i > 0; --i) {
      const int x = static_cast<int>(u01(rng) * small.width), y = static_cast<int>(u01(rng) * small.height);
      const int fu = std::min(cam.width - 1, static_cast<int>(x / scale)),
                fv = std::min(cam.height - 1, static_cast<int>(y / scale));
      if (f.surface.at<std::uint8_t>(fv, fu) == 255) continue;
      cv::Mat mask = cv::Mat::zeros(small, CV_8U);
      const bool crackLike = u01(rng) < 0.45;
      if (crackLike) {
        const double a = u01(rng) * M_PI, len = 12 + 40 * u01(rng);
        cv::line(mask, cv::Point(x, y),
                 cv::Point(static_cast<int>(x + len * std::cos(a)), static_cast<int>(y + len * std::sin(a))), 255, 2);
      } else {
        cv::ellipse(mask, cv::Point(x, y),
                    cv::Size(static_cast<int>(3 + 12 * u01(rng)), static_cast<int>(3 + 10 * u01(rng))), u01(rng) * 180, 0,
                    360, 255, cv::FILLED);
      }
      Detection det;
      det.cls = crackLike ? 0 : 1 + static_cast<int>(u01(rng) * 8) % 8;
      det.confidence = 0.2 + 0.4 * u01(rng);
      det.polygons = polygonsFrom(mask, scale, o, rng);
      if (!det.polygons.empty()) {
        out.push_back(std::move(det));
        ++L.randomFalsePositives;
      }
    }
  }
};

}  // namespace

std::vector<Detection> simulateDetections(const World& w, const geom::Camera& cam, const geom::Pose& pose,
                                          const RgbFrame& f, const DetectorOptions& o, std::uint64_t seed,
                                          int frameIndex, DetectionLog* log) {
  DetectionLog scratch;
  ImageSimulation sim(w, cam, pose, f, o, seed, frameIndex, log ? *log : scratch);
  sim.defects();
  sim.distractors();
  sim.randomFalsePositives();
  return std::move(sim.out);
}

DetectorStats detectorStats(int groundTruth, const std::vector<DetectionLog>& logs, double tau) {
  DetectorStats s;
  std::map<int, std::pair<int, int>> truth;  // id -> (views observing, views detecting)
  auto& distractor = s.distractorFrames;
  s.groundTruth = groundTruth;
  for (const auto& L : logs) {
    for (int id : L.observed) ++truth[id].first;
    for (int id : L.detected) ++truth[id].second;
    for (int id : L.distractorsSeen) ++distractor[id].first;
    for (int id : L.distractorsFired) ++distractor[id].second;
    s.randomFalsePositives += L.randomFalsePositives;
  }
  for (const auto& [id, c] : truth) {
    s.detectedAnywhere += c.second > 0;
    s.survivingTruth += c.second > 0 && c.second >= tau * c.first;
  }
  for (const auto& [id, c] : distractor) {
    s.distractorClusters += c.second > 0;
    s.survivingDistractors += c.second > 0 && c.second >= tau * c.first;
  }
  auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  s.recallNoVote = ratio(s.detectedAnywhere, groundTruth);
  s.precisionNoVote = ratio(s.detectedAnywhere, s.detectedAnywhere + s.distractorClusters + s.randomFalsePositives);
  s.recallVote = ratio(s.survivingTruth, groundTruth);
  s.precisionVote = ratio(s.survivingTruth, s.survivingTruth + s.survivingDistractors);
  return s;
}

std::string toYoloSeg(const std::vector<Detection>& dets, int width, int height) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  for (const auto& d : dets)
    for (const auto& poly : d.polygons) {
      s << d.cls;
      s.precision(6);
      for (const auto& p : poly)
        s << ' ' << std::clamp(p.x / width, 0.0f, 1.0f) << ' ' << std::clamp(p.y / height, 0.0f, 1.0f);
      s.precision(5);
      s << ' ' << d.confidence << '\n';
    }
  return s.str();
}

cv::Mat toLabelMap(const std::vector<Detection>& dets, int width, int height) {
  cv::Mat m = cv::Mat::zeros(height, width, CV_8U);
  for (const auto& d : dets) {
    std::vector<std::vector<cv::Point>> polys;
    for (const auto& poly : d.polygons) {
      std::vector<cv::Point> ip;
      for (const auto& p : poly)
        ip.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
      polys.push_back(std::move(ip));
    }
    cv::fillPoly(m, polys, d.cls + 1);
  }
  return m;
}

}  // namespace dm::synth
