// Crack measurement against the synthetic scene's ground truth: each crack of two `ci` worlds (each with its own
// photometry drawn from its seed: transfer curve, blur, noise, texture, the cracks' interior reflectance) seen
// whole from 50-70 cm, frontally and obliquely, rendered with the Femto Bolt-like sensor, depth aligned by the
// reference kernels; the region is the crack's polyline drawn a few pixels wider than the crack, as a
// segmentation mask is. The widths are calibrated and fused over the views as a run does; the estimator gets
// the images' transfer curve (a dataset states it) and nothing else of the photometry.
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "quantify/crack.h"
#include "quantify/crack_width.h"
#include "scale/align.h"
#include "support/ci_world.h"
#include "support/gpu.h"
#include "support/view_rig.h"
#include "synth/render.h"

using namespace dm;
using Eigen::Vector3d;

namespace {

struct Truth {
  int defect;
  double mean, max, length, end;
};

struct World {
  std::vector<Truth> truth;
  std::vector<std::vector<quantify::CrackMeasurement>> seen;  // per crack, per view
  std::vector<std::vector<geom::Pose>> poses;
  std::string transfer;
};

World measureAll(std::uint64_t seed, int width, int height) {
  auto ci = test::ciWorld(seed);
  const auto rig = test::viewRig(width, height);
  const auto& sensor = rig.sensor;
  scale::Aligner aligner(test::refBackend(), sensor.depth, sensor.rgb, sensor.depthToRgb, 1.0);
  quantify::CrackOptions o;
  o.transfer = ci.world.photometry.transfer;
  World out;
  out.transfer = o.transfer.name();
  int k = 0;
  for (const auto& d : ci.world.defects) {
    if (d.cls != 0) continue;
    const auto& s = ci.world.scene.surfaces[d.surface];
    Eigen::Vector2d mid = Eigen::Vector2d::Zero();
    for (const auto& p : d.points) mid += p;
    mid /= d.points.size();
    const Vector3d c = s.point(mid.x(), mid.y());
    std::vector<quantify::CrackMeasurement> views;
    std::vector<geom::Pose> poses;
    for (double tilt : {0.0, 30.0, -20.0}) {
      const double dist = 500 + 200 * ((k++ * 37) % 100) / 100.0;  // 50-70 cm
      const geom::Pose pose = test::facing(s, c, tilt, dist);
      bool whole = true;
      std::vector<cv::Point2d> px;
      for (const auto& p : d.points) {
        const auto q = sensor.rgb.project(pose.apply(s.point(p.x(), p.y())));
        if (!q || !sensor.rgb.inside(*q, 20)) whole = false;
        else px.emplace_back(q->x(), q->y());
      }
      if (!whole) continue;
      const auto frame = synth::renderRgb(ci.world, sensor, rig.rgbRays, pose, 1.0, 77 + k);
      const cv::Mat depth = synth::renderDepth(ci.world, sensor, rig.depthRays, pose, 91 + k);
      const auto al = aligner.align(std::span<const std::uint16_t>(depth.ptr<std::uint16_t>(), depth.total()));
      cv::Mat region = cv::Mat::zeros(sensor.rgb.height, sensor.rgb.width, CV_8U);
      const double pxMm = dist / sensor.rgb.fx;
      for (std::size_t i = 0; i + 1 < px.size(); ++i) {
        const int thick = static_cast<int>(std::lround(0.5 * (d.widths[i] + d.widths[i + 1]) / pxMm)) + 4;
        cv::line(region, cv::Point(int(std::lround(px[i].x)), int(std::lround(px[i].y))),
                 cv::Point(int(std::lround(px[i + 1].x)), int(std::lround(px[i + 1].y))), 255, thick, cv::LINE_8);
      }
      views.push_back(quantify::measureCrack(region, frame.bgr, sensor.rgb, al.depth, al.sx, al.sy, o, aligner.outputRays()));
      poses.push_back(pose);
    }
    if (views.empty()) continue;
    out.truth.push_back({d.id, d.meanWidth, d.maxWidth, d.length, d.endToEnd});
    out.seen.push_back(std::move(views));
    out.poses.push_back(std::move(poses));
  }
  return out;
}

}  // namespace

TEST_CASE("crack widths fused over views, lengths and their intervals against ground truth", "[quantify][crack][synth]") {
  double widthAbs = 0, worstLength = 0;
  int cracks = 0, meanInside = 0, lengthInside = 0, lengthChecks = 0;
  for (std::uint64_t seed : {5, 9}) {
    const World w = measureAll(seed, 1280, 720);
    REQUIRE(w.truth.size() >= 3);
    quantify::CrackOptions o;
    std::vector<std::vector<quantify::CrackView>> views(w.truth.size());
    for (std::size_t c = 0; c < w.truth.size(); ++c)
      for (std::size_t v = 0; v < w.seen[c].size(); ++v) views[c].push_back({int(v), w.poses[c][v], &w.seen[c][v]});
    const auto cal = quantify::calibrateWidths(views, o);
    WARN("seed " << seed << ": blur " << cal.blurPx << " +- " << cal.blurSigmaPx << " px from " << cal.blurStretches << " stretches");
    for (std::size_t c = 0; c < w.truth.size(); ++c) {
      const Truth& t = w.truth[c];
      const auto f = quantify::fuseWidth(views[c], cal.cracks[c], cal, o);
      INFO("seed " << seed << " (" << w.transfer << ") crack " << t.defect);
      WARN("seed " << seed << " (" << w.transfer << ") crack " << t.defect << ": width " << f.mean.value << " +- "
                   << f.mean.uncertainty << " (gt " << t.mean << "), max " << f.max.value << " +- " << f.max.uncertainty
                   << " (gt " << t.max << "), contrast " << f.contrast << " +- " << f.contrastSigma << " ("
                   << f.contrastSource << "), " << f.views << " views, " << f.cells << " cells");
      // Never an impossible value, and an interval that says something.
      REQUIRE(std::isfinite(f.mean.value));
      CHECK(f.mean.value >= 0);
      CHECK(f.max.value >= f.mean.value);
      CHECK(f.mean.uncertainty > 0);
      CHECK(f.mean.uncertainty < 3 * std::max(t.mean, 0.2));
      CHECK(f.views == static_cast<int>(w.seen[c].size()));
      ++cracks;
      widthAbs += std::abs(f.mean.value - t.mean);
      meanInside += std::abs(f.mean.value - t.mean) <= f.mean.uncertainty;
      for (const auto& m : w.seen[c]) {
        const double lenErr = (m.length.value - t.length) / t.length;
        worstLength = std::max(worstLength, std::abs(lenErr));
        ++lengthChecks;
        lengthInside += std::abs(m.length.value - t.length) <= m.length.uncertainty;
      }
    }
  }
  const double mae = widthAbs / cracks;
  WARN("fused width MAE " << mae << " mm over " << cracks << " cracks, truth inside the 95 % interval " << meanInside << "/"
                          << cracks << "; worst length error " << 100 * worstLength << " %, inside " << lengthInside << "/"
                          << lengthChecks);
  // 1280x720 at 50-70 cm is 0.5-0.7 mm a pixel: no crack here is resolved, the contrast is the configured
  // prior's, and the interval carries it (README, Accuracy).
  CHECK(mae <= 0.35);
  CHECK(meanInside >= 0.8 * cracks);
  CHECK(worstLength <= 0.03);
  CHECK(lengthInside >= 0.9 * lengthChecks);
}
