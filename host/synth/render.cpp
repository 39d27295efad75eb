#include "render.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace dm::synth {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// Interior reflectance along a crack: a base drawn in the photometry's range, varying smoothly along it.
void drawReflectance(Defect& d, const Photometry& ph, std::mt19937_64& rng) {
  auto u = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  const double base = u(ph.crackReflectanceMin, ph.crackReflectanceMax);
  const double lambda = u(100, 400), phase = u(0, 2 * M_PI);
  d.reflectance.clear();
  double s = 0;
  for (std::size_t i = 0; i < d.points.size(); ++i) {
    if (i > 0) s += (d.points[i] - d.points[i - 1]).norm();
    const double r = base * (1 + ph.crackReflectanceVariation * std::sin(2 * M_PI * s / lambda + phase));
    d.reflectance.push_back(std::clamp(r, ph.crackReflectanceMin, ph.crackReflectanceMax));
  }
}

std::vector<Defect> withReflectance(std::vector<Defect> defects, const Photometry& ph, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0xD1B54A32D192ED03ull + 0x7EF1);
  for (auto& d : defects)
    if (d.isCrack() && d.reflectance.size() != d.points.size()) drawReflectance(d, ph, rng);
  return defects;
}

}  // namespace

World::World(Scene s, std::vector<Defect> d, std::uint64_t seed, const Photometry& ph)
    : scene(std::move(s)),
      defects(withReflectance(std::move(d), ph, seed)),
      photometry(ph),
      index(scene, defects, 25.0, 15.0),
      texture(scene, seed, ph) {}

namespace {

double hashUnit(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  return unitHash(static_cast<std::int64_t>(a), static_cast<std::int64_t>(b),
                  static_cast<std::uint32_t>(seed ^ (seed >> 32)));
}
double hashGauss(std::uint64_t seed, std::uint64_t a, std::uint64_t b) {
  const double u1 = hashUnit(seed, a, b), u2 = hashUnit(seed + 0x51ED, a, b);
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

struct Sample {
  bool hit = false;
  int surface = -1;
  int defect = -1;
  double z = 0;
  double s = 0, t = 0, distance = 0;
  Vector3d radiance = Vector3d::Zero();
};

// One ray of the RGB camera: hit, albedo with defects, headlight shading.
Sample shade(const World& w, const geom::Pose& pose, const Vector3d& centre, const Vector3d& dirCam, double exposure) {
  Sample out;
  const Vector3d dc = dirCam.normalized();
  const Vector3d dir = pose.R.transpose() * dc;
  const auto hit = w.scene.intersect(centre, dir);
  if (!hit) {
    out.radiance = Vector3d::Constant(0.03 * exposure);
    return out;
  }
  out.hit = true;
  out.surface = hit->surface;
  out.z = hit->distance * dc.z();
  out.s = hit->s;
  out.t = hit->t;
  out.distance = hit->distance;
  Vector3d albedo = w.texture.concrete(hit->surface, hit->s, hit->t);
  for (int id : w.index.near(hit->surface, hit->s, hit->t)) {
    const Defect& d = w.defects[id];
    if (d.contains(Vector2d(hit->s, hit->t))) {
      albedo = w.texture.withDefect(albedo, d, hit->surface, hit->s, hit->t);
      out.defect = id;  // later defects (cracks are placed first) draw over earlier ones
    }
  }
  const Vector3d n = w.scene.surfaces[hit->surface].normal();
  const double cosI = std::max(0.0, -dir.dot(n));
  const double falloff = std::clamp(std::pow(600.0 / hit->distance, 2), 0.3, 3.0);
  const double v = w.photometry.vignetting;
  const double vignette = (1 - v) + v * std::pow(dc.z(), 4);
  out.radiance = exposure * vignette * albedo * (0.28 + 0.8 * cosI * falloff);
  return out;
}

}  // namespace

RayTable makeRayTable(const geom::Camera& cam, int side) {
  RayTable t;
  t.width = cam.width;
  t.height = cam.height;
  t.perPixel = side * side;
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height * t.perPixel;
  t.x.resize(n);
  t.y.resize(n);
  std::size_t k = 0;
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u)
      for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i, ++k) {
          const Vector2d px(u + (i + 0.5) / side - 0.5, v + (j + 0.5) / side - 0.5);
          const auto r = cam.unproject(px);
          t.x[k] = r ? static_cast<float>(r->x()) : NAN;
          t.y[k] = r ? static_cast<float>(r->y()) : NAN;
        }
  return t;
}

RgbFrame renderRgb(const World& w, const Sensor& sensor, const RayTable& rays, const geom::Pose& pose, double exposure,
                   std::uint64_t seed, bool keepLinear) {
  const geom::Camera& cam = sensor.rgb;
  const int W = cam.width, H = cam.height;
  RgbFrame f;
  f.bgr.create(H, W, CV_8UC3);
  f.instance = cv::Mat::zeros(H, W, CV_16U);
  f.zbuf = cv::Mat::zeros(H, W, CV_32F);
  f.surface = cv::Mat(H, W, CV_8U, cv::Scalar(255));
  const Vector3d centre = pose.center();
  std::vector<Vector3d> rad(static_cast<std::size_t>(W) * H);
  std::vector<std::uint8_t> refine(static_cast<std::size_t>(W) * H, 0);
  auto rayAt = [&](int u, int v) {
    const std::size_t k = static_cast<std::size_t>(v) * W + u;
    return Vector2d(rays.x[k], rays.y[k]);
  };

  // Pass 1: pixel centres.
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * W + u;
      const Vector2d r = rayAt(u, v);
      if (!std::isfinite(r.x())) {
        rad[k] = Vector3d::Zero();
        continue;
      }
      const Sample s = shade(w, pose, centre, Vector3d(r.x(), r.y(), 1), exposure);
      rad[k] = s.radiance;
      if (!s.hit) continue;
      f.zbuf.at<float>(v, u) = static_cast<float>(s.z);
      f.surface.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(s.surface);
      if (s.defect >= 0) f.instance.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(s.defect + 1);
      // Within two pixel footprints of a defect's edge: refine.
      const double reach = 2.0 * s.distance / cam.fx;
      for (int id : w.index.near(s.surface, s.s, s.t)) {
        const Defect& d = w.defects[id];
        if (s.s > d.lo.x() - reach && s.s < d.hi.x() + reach && s.t > d.lo.y() - reach && s.t < d.hi.y() + reach &&
            d.edgeDistance(Vector2d(s.s, s.t)) < reach) {
          refine[k] = 1;
          break;
        }
      }
    }
  }
  // Depth edges: a neighbour on another surface.
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::uint8_t s = f.surface.at<std::uint8_t>(v, u);
      if ((u > 0 && f.surface.at<std::uint8_t>(v, u - 1) != s) ||
          (u + 1 < W && f.surface.at<std::uint8_t>(v, u + 1) != s) ||
          (v > 0 && f.surface.at<std::uint8_t>(v - 1, u) != s) ||
          (v + 1 < H && f.surface.at<std::uint8_t>(v + 1, u) != s))
        refine[static_cast<std::size_t>(v) * W + u] = 1;
    }
  // Pass 2: supersample the marked pixels on a regular n x n grid (the ray interpolated from the table).
  const int n = std::max(1, sensor.rgbSamples);
  std::vector<std::pair<int, int>> cover;
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * W + u;
      if (!refine[k]) continue;
      const Vector2d r = rayAt(u, v);
      const Vector2d ru = (rayAt(std::min(u + 1, W - 1), v) - rayAt(std::max(u - 1, 0), v)) /
                          (std::min(u + 1, W - 1) - std::max(u - 1, 0));
      const Vector2d rv = (rayAt(u, std::min(v + 1, H - 1)) - rayAt(u, std::max(v - 1, 0))) /
                          (std::min(v + 1, H - 1) - std::max(v - 1, 0));
      if (!r.allFinite() || !ru.allFinite() || !rv.allFinite()) continue;
      Vector3d sum = Vector3d::Zero();
      cover.clear();
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const Vector2d q = r + ((i + 0.5) / n - 0.5) * ru + ((j + 0.5) / n - 0.5) * rv;
          const Sample s = shade(w, pose, centre, Vector3d(q.x(), q.y(), 1), exposure);
          sum += s.radiance;
          if (s.defect < 0) continue;
          auto it = std::find_if(cover.begin(), cover.end(), [&](auto& c) { return c.first == s.defect; });
          if (it == cover.end())
            cover.push_back({s.defect, 1});
          else
            ++it->second;
        }
      rad[k] = sum / (n * n);
      int best = -1, bestCount = 0;
      for (auto [id, c] : cover)
        if (c > bestCount) best = id, bestCount = c;
      // The defect covering most of the pixel. An area defect must also cover more of it than the background
      // does (a tie keeps the pixel centre's answer), so its mask neither grows nor shrinks it on average; a
      // crack marks every pixel it crosses, however thin.
      if (best >= 0 && w.defects[best].isCrack())
        f.instance.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(best + 1);
      else if (2 * bestCount > n * n)
        f.instance.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(best + 1);
      else if (2 * bestCount < n * n)
        f.instance.at<std::uint16_t>(v, u) = 0;
    }
  }
  if (keepLinear) {
    f.linear.create(H, W, CV_32FC3);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const Vector3d& c = rad[static_cast<std::size_t>(v) * W + u];
        f.linear.at<cv::Vec3f>(v, u) =
            cv::Vec3f(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()));
      }
  }
  // Optics: a Gaussian point spread on the linear radiance (beside the pixel integration done above).
  const Photometry& ph = w.photometry;
  cv::Mat radiance(H, W, CV_32FC3);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Vector3d& c = rad[static_cast<std::size_t>(v) * W + u];
      radiance.at<cv::Vec3f>(v, u) = cv::Vec3f(float(c.z()), float(c.y()), float(c.x()));  // BGR order
    }
  if (ph.blurSigmaPx > 0) cv::GaussianBlur(radiance, radiance, cv::Size(), ph.blurSigmaPx, ph.blurSigmaPx, cv::BORDER_REFLECT);
  // Sensor: the transfer curve, read and shot noise, quantization.
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const cv::Vec3f& c = radiance.at<cv::Vec3f>(v, u);
      cv::Vec3b& px = f.bgr.at<cv::Vec3b>(v, u);
      for (int ch = 0; ch < 3; ++ch) {
        const double clean = 255.0 * ph.transfer.encode(c[ch]);
        const double sigma = ph.readNoiseDn + ph.shotNoise * std::sqrt(clean);
        const double val = clean + sigma * hashGauss(seed, static_cast<std::uint64_t>(v) * W + u, ch);
        px[ch] = static_cast<std::uint8_t>(std::clamp(std::lround(val), 0l, 255l));
      }
    }
  return f;
}

cv::Mat renderDepth(const World& w, const Sensor& sensor, const RayTable& rays, const geom::Pose& worldToRgb,
                    std::uint64_t seed) {
  const geom::Camera& cam = sensor.depth;
  const DepthNoise& nz = sensor.noise;
  const geom::Pose worldToDepth = sensor.depthToRgb.inverse() * worldToRgb;
  const Vector3d centre = worldToDepth.center();
  const double cosMax = std::cos(nz.maxIncidenceDeg * M_PI / 180);
  cv::Mat depth = cv::Mat::zeros(cam.height, cam.width, CV_16U);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const std::uint64_t pix = static_cast<std::uint64_t>(v) * cam.width + u;
      double zs[16];
      int surf[16];
      int hits = 0, misses = 0;
      for (int k = 0; k < rays.perPixel; ++k) {
        const std::size_t idx = pix * rays.perPixel + k;
        if (!std::isfinite(rays.x[idx])) {
          ++misses;
          continue;
        }
        const Vector3d dc = Vector3d(rays.x[idx], rays.y[idx], 1).normalized();
        const Vector3d dir = worldToDepth.R.transpose() * dc;
        const auto hit = w.scene.intersect(centre, dir);
        if (!hit || -dir.dot(w.scene.surfaces[hit->surface].normal()) < cosMax) {
          ++misses;
          continue;
        }
        zs[hits] = hit->distance * dc.z();
        surf[hits++] = hit->surface;
      }
      if (hits == 0) continue;
      double lo = zs[0], hi = zs[0], mean = 0;
      bool oneSurface = true;
      for (int k = 0; k < hits; ++k) {
        lo = std::min(lo, zs[k]);
        hi = std::max(hi, zs[k]);
        mean += zs[k];
        oneSurface &= surf[k] == surf[0];
      }
      mean /= hits;
      const bool mixed = misses > 0 || hi - lo > nz.edgeJumpMm || (!oneSurface && hi - lo > 5);
      if (mixed && hashUnit(seed, pix, 1) >= nz.edgeMixed) continue;  // dropped, as ToF edge filters do
      if (hashUnit(seed, pix, 2) < nz.dropout) continue;
      const double z = mean + (nz.baseMm + nz.relative * mean) * hashGauss(seed, pix, 3);
      if (z < nz.minRangeMm || z > nz.maxRangeMm) continue;
      depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(z));
    }
  }
  return depth;
}

double trueDepthAt(const World& w, const geom::Camera& cam, const geom::Pose& pose, double u, double v) {
  const auto r = cam.unproject(Vector2d(u, v));
  if (!r) return 0;
  const Vector3d dc = r->normalized();
  const auto hit = w.scene.intersect(pose.center(), pose.R.transpose() * dc);
  return hit ? hit->distance * dc.z() : 0;
}

}  // namespace dm::synth
