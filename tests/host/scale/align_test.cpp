// The scale-map stage against geometry: a plane at a known pose, and the synthetic scene.
#include "scale/align.h"

#include <algorithm>
#include <catch2/catch_test_macros.hpp>
#include <cmath>

#include "support/ci_world.h"
#include "support/gpu.h"
#include "synth/render.h"
#include "synth/synth.h"
#include "synth/trajectory.h"

using namespace dm;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

// A plane through (0, 0, 600) in the RGB frame, tilted by `tiltDeg` about the camera's x axis.
struct Plane {
  Vector3d n, p0;
  explicit Plane(double tiltDeg)
      : n(0, -std::sin(tiltDeg * M_PI / 180), -std::cos(tiltDeg * M_PI / 180)), p0(0, 0, 600) {}
  // Camera-frame z where the ray (x, y, 1) from `origin` (a point in the same frame) meets the plane.
  double zAlong(const Vector3d& origin, const Vector3d& dir) const { return (p0 - origin).dot(n) / dir.dot(n); }
};

std::vector<std::uint16_t> planeDepth(const Plane& pl, const geom::Camera& depth, const geom::Pose& depthToRgb,
                                      double unit) {
  const geom::Pose rgbToDepth = depthToRgb.inverse();
  const Vector3d o = depthToRgb.t;  // depth camera centre in the RGB frame
  std::vector<std::uint16_t> img(static_cast<std::size_t>(depth.width) * depth.height, 0);
  for (int v = 0; v < depth.height; ++v)
    for (int u = 0; u < depth.width; ++u) {
      const auto r = depth.unproject(Vector2d(u, v));
      if (!r) continue;
      const Vector3d dirRgb = depthToRgb.R * *r;
      const double s = pl.zAlong(o, dirRgb);
      if (s <= 0) continue;
      const double zd = (rgbToDepth.apply(o + s * dirRgb)).z();
      if (zd > 0 && zd / unit < 65535)
        img[static_cast<std::size_t>(v) * depth.width + u] = static_cast<std::uint16_t>(std::lround(zd / unit));
    }
  return img;
}

// The footprint of pixel (u, v) on the plane, from the camera model itself: z² |J| / |n . (x, y, 1)| with |J| the
// determinant of d(x, y)/d(u, v) of the undistorted ray, by central differences of 1e-3 px in double (for a
// pinhole: z² cos(alpha) / (fx fy cos(incidence))).
double footprint(const geom::Camera& cam, const Plane& pl, int u, int v) {
  const double h = 1e-3;
  const auto r = cam.unproject(Vector2d(u, v));
  const auto ru1 = cam.unproject(Vector2d(u + h, v)), ru0 = cam.unproject(Vector2d(u - h, v));
  const auto rv1 = cam.unproject(Vector2d(u, v + h)), rv0 = cam.unproject(Vector2d(u, v - h));
  const Vector3d du = (*ru1 - *ru0) / (2 * h), dv = (*rv1 - *rv0) / (2 * h);
  const double jac = std::abs(du.x() * dv.y() - du.y() * dv.x());
  const double z = pl.zAlong(Vector3d::Zero(), *r);
  return z * z * jac / std::abs(r->dot(pl.n));
}

// Per-pixel footprint at the image's four corners (24x24-pixel blocks inside a 4-pixel margin, where the
// lens distortion is strongest): the largest of the corners' median relative errors, and the worst pixel's.
std::pair<double, double> cornerError(const scale::AlignedFrame& f, const geom::Camera& cam, const Plane& pl) {
  double worstMedian = 0, worst = 0;
  for (int cu : {0, 1})
    for (int cv : {0, 1}) {
      std::vector<double> err;
      for (int dv = 0; dv < 24; ++dv)
        for (int du = 0; du < 24; ++du) {
          const int u = cu ? cam.width - 5 - du : 4 + du, v = cv ? cam.height - 5 - dv : 4 + dv;
          const float a = f.area[static_cast<std::size_t>(v) * cam.width + u];
          if (std::isnan(a)) continue;
          const double t = footprint(cam, pl, u, v);
          err.push_back(std::abs(a - t) / t);
        }
      if (err.size() < 24 * 24 / 2) return {1.0, 1.0};
      std::sort(err.begin(), err.end());
      worstMedian = std::max(worstMedian, err[err.size() / 2]);
      worst = std::max(worst, err.back());
    }
  return {worstMedian, worst};
}

void planeChecks(Backend& backend, double tilt, bool rgbDistortion, double outScale = 1.0) {
  synth::Sensor s = synth::femtoBoltLike(960, 540, 512, 512);
  if (!rgbDistortion) s.rgb.dist = {};
  const double unit = 0.05;  // mm per depth unit: quantization far below the 0.1 mm asked for
  const Plane pl(tilt);
  const auto img = planeDepth(pl, s.depth, s.depthToRgb, unit);
  scale::AlignOptions ao;
  ao.outScale = outScale;
  scale::Aligner al(backend, s.depth, s.rgb, s.depthToRgb, unit, ao);
  const scale::AlignedFrame f = al.align(img);
  const geom::Camera& cam = al.outputCamera();
  REQUIRE(f.width == static_cast<int>(std::lround(960 * outScale)));
  // Pixels whose plane point the sensor can measure: 16-bit depth in 0.05 mm units reaches 3.27 m, and a ToF
  // sensor returns nothing beyond 80 degrees incidence.
  int inner = 0, valid = 0, areaChecked = 0;
  double worstDepth = 0, worstScale = 0, worstPixelArea = 0;
  std::vector<double> pixelErr;
  const int B = 32;  // area is measured as sums over regions: check 32x32-pixel blocks too
  std::vector<double> blockSum((cam.width / B + 1) * (cam.height / B + 1), 0), blockTrue(blockSum.size(), 0);
  std::vector<int> blockCount(blockSum.size(), 0);
  for (int v = cam.height / 8; v < cam.height * 7 / 8; ++v)
    for (int u = cam.width / 8; u < cam.width * 7 / 8; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
      const auto r = cam.unproject(Vector2d(u, v));
      const double z = pl.zAlong(Vector3d::Zero(), *r);
      if (z <= 0 || z > 3000 || std::abs(r->normalized().dot(pl.n)) < std::cos(80 * M_PI / 180)) continue;
      ++inner;
      if (f.depth[i] <= 0) continue;
      ++valid;
      worstDepth = std::max(worstDepth, std::abs(f.depth[i] - z));
      worstScale = std::max(worstScale, std::abs(f.sx[i] - f.depth[i] / cam.fx) / (f.depth[i] / cam.fx));
      if (!std::isnan(f.area[i])) {
        const double analytic = footprint(cam, pl, u, v);
        pixelErr.push_back(std::abs(f.area[i] - analytic) / analytic);
        worstPixelArea = std::max(worstPixelArea, pixelErr.back());
        const std::size_t b = static_cast<std::size_t>(v / B) * (cam.width / B + 1) + u / B;
        blockSum[b] += f.area[i];
        blockTrue[b] += analytic;
        ++blockCount[b];
        ++areaChecked;
      }
    }
  double worstBlock = 0;
  for (std::size_t b = 0; b < blockSum.size(); ++b)
    if (blockCount[b] == B * B) worstBlock = std::max(worstBlock, std::abs(blockSum[b] - blockTrue[b]) / blockTrue[b]);
  std::sort(pixelErr.begin(), pixelErr.end());
  const double medianPixel = pixelErr.empty() ? 0 : pixelErr[pixelErr.size() / 2];
  INFO((backend.onGpu() ? "gpu" : "reference") << ", tilt " << tilt << " deg, rgb distortion " << rgbDistortion << ": " << valid
                                   << " of " << inner << " measurable inner pixels valid; worst depth error "
                                   << worstDepth << " mm, sx " << worstScale << " rel; area over " << areaChecked
                                   << " pixels: worst 32x32 block " << worstBlock << ", median pixel " << medianPixel
                                   << ", worst pixel " << worstPixelArea << " rel");
  CHECK(valid >= 0.97 * inner);
  CHECK(worstDepth < 0.1);
  CHECK(worstScale < 1e-4);
  CHECK(areaChecked >= 0.95 * valid);
  CHECK(worstBlock < 1e-3);
  CHECK(medianPixel < 1e-3);
  // Where the lens distorts most: each pixel's footprint within 0.2 % (a fronto-parallel plane fills the corners).
  if (tilt == 0.0) {
    const auto [median, worst] = cornerError(f, cam, pl);
    INFO("corners: median pixel " << median << " rel (worst corner), worst pixel " << worst);
    CHECK(median < 2e-3);
    CHECK(worst < 5e-3);  // one pixel's chords carry the depth's interpolation and quantization
  }
}

}  // namespace

TEST_CASE("a plane at a known pose: aligned depth within 0.1 mm, sx exact, footprint area within 0.1 % over regions",
          "[scale][align]") {
  for (double tilt : {0.0, 30.0, 60.0, 75.0}) {
    planeChecks(test::gpuBackend(), tilt, true);
    planeChecks(test::gpuBackend(), tilt, false);
  }
  planeChecks(test::refBackend(), 60.0, false);    // the reference path alone (no Vulkan), once
  planeChecks(test::gpuBackend(), 30.0, false, 0.5);  // aligned at half and quarter resolution
  planeChecks(test::gpuBackend(), 30.0, true, 0.25);
}

TEST_CASE("the synthetic scene's depth and poses reproduce its RGB-space depth", "[scale][align][synth]") {
  const test::CiWorld ci = test::ciWorld(31);
  const auto& [world, poses, sensor] = ci;
  const auto rgbRays = synth::makeRayTable(sensor.rgb, 1);
  const auto depthRays = synth::makeRayTable(sensor.depth, 2);
  scale::Aligner al(test::gpuBackend(), sensor.depth, sensor.rgb, sensor.depthToRgb, 1.0);
  for (int frame : {1, 8}) {
    const synth::RgbFrame rgb = synth::renderRgb(world, sensor, rgbRays, poses[frame], 1.0, 3);
    const cv::Mat depth = synth::renderDepth(world, sensor, depthRays, poses[frame], 4);
    const auto f = al.align(std::span<const std::uint16_t>(depth.ptr<std::uint16_t>(), depth.total()));
    std::vector<double> err;
    int truth = 0;
    for (int v = 2; v < rgb.zbuf.rows - 2; ++v)
      for (int u = 2; u < rgb.zbuf.cols - 2; ++u) {
        const float z = rgb.zbuf.at<float>(v, u);
        if (z <= 0) continue;
        bool edge = false;  // skip pixels next to another surface
        for (int dv = -2; dv <= 2; ++dv)
          for (int du = -2; du <= 2; ++du)
            edge |= rgb.surface.at<std::uint8_t>(v + dv, u + du) != rgb.surface.at<std::uint8_t>(v, u);
        if (edge) continue;
        ++truth;
        const float d = f.depth[static_cast<std::size_t>(v) * f.width + u];
        if (d > 0) err.push_back(std::abs(d - z));
      }
    std::sort(err.begin(), err.end());
    const double median = err[err.size() / 2], p95 = err[err.size() * 95 / 100];
    INFO("frame " << frame << ": " << err.size() << " of " << truth << " pixels have aligned depth; |error| median "
                  << median << " mm, 95th percentile " << p95 << " mm");
    CHECK(err.size() >= 0.9 * truth);
    CHECK(median < 1.5);  // sensor noise at 0.5-0.9 m is 1.0-1.4 mm sigma
    CHECK(p95 < 5.0);
  }
}
