// Crack measurement against the synthetic scene's ground truth: each crack of the `ci` world seen whole from
// 50-70 cm, frontally and obliquely, rendered with the Femto Bolt-like sensor (ToF depth noise), depth aligned
// by the reference kernels; the region is the crack's polyline drawn a few pixels wider than the crack, as a
// segmentation mask is.
#include <catch2/catch_test_macros.hpp>
#include <opencv2/imgproc.hpp>

#include "quantify/crack.h"
#include "scale/align.h"
#include "support/ci_world.h"
#include "support/gpu.h"
#include "support/view_rig.h"
#include "synth/render.h"

using namespace dm;
using Eigen::Vector3d;

namespace {

struct Seen {
  int defect;
  double tiltDeg, distance;
  quantify::CrackMeasurement m;
  double gtMean, gtMax, gtLength, gtEnd;
};

std::vector<Seen> measureAll(int width, int height, const std::vector<double>& tilts) {
  auto ci = test::ciWorld(5);
  const auto rig = test::viewRig(width, height);
  const auto& sensor = rig.sensor;
  const auto& rgbRays = rig.rgbRays;
  const auto& depthRays = rig.depthRays;
  scale::Aligner aligner(test::refBackend(), sensor.depth, sensor.rgb, sensor.depthToRgb, 1.0);
  std::vector<Seen> out;
  int k = 0;
  for (const auto& d : ci.world.defects) {
    if (d.cls != 0) continue;
    const auto& s = ci.world.scene.surfaces[d.surface];
    Eigen::Vector2d mid = Eigen::Vector2d::Zero();
    for (const auto& p : d.points) mid += p;
    mid /= d.points.size();
    const Vector3d c = s.point(mid.x(), mid.y());
    for (double tilt : tilts) {
      const double dist = 500 + 200 * ((k++ * 37) % 100) / 100.0;  // 50-70 cm
      const geom::Pose pose = test::facing(s, c, tilt, dist);
      // Whole crack in view, with margin.
      bool whole = true;
      std::vector<cv::Point2d> px;
      for (const auto& p : d.points) {
        const auto q = sensor.rgb.project(pose.apply(s.point(p.x(), p.y())));
        if (!q || !sensor.rgb.inside(*q, 20)) whole = false;
        else px.emplace_back(q->x(), q->y());
      }
      if (!whole) continue;
      const auto frame = synth::renderRgb(ci.world, sensor, rgbRays, pose, 1.0, 77 + k);
      const cv::Mat depth = synth::renderDepth(ci.world, sensor, depthRays, pose, 91 + k);
      const auto al = aligner.align(std::span<const std::uint16_t>(depth.ptr<std::uint16_t>(), depth.total()));
      cv::Mat region = cv::Mat::zeros(sensor.rgb.height, sensor.rgb.width, CV_8U);
      const double pxMm = dist / sensor.rgb.fx;
      for (std::size_t i = 0; i + 1 < px.size(); ++i) {
        const int thick = static_cast<int>(std::lround(0.5 * (d.widths[i] + d.widths[i + 1]) / pxMm)) + 3;
        cv::line(region, cv::Point(int(std::lround(px[i].x)), int(std::lround(px[i].y))),
                 cv::Point(int(std::lround(px[i + 1].x)), int(std::lround(px[i + 1].y))), 255, thick, cv::LINE_8);
      }
      Seen seen{d.id, tilt, dist, {}, d.meanWidth, d.maxWidth, d.length, d.endToEnd};
      seen.m = quantify::measureCrack(region, frame.bgr, sensor.rgb, al.depth, al.sx, al.sy);
      out.push_back(seen);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("crack width, length and their uncertainties against ground truth", "[quantify][crack][synth]") {
  const auto seen = measureAll(1280, 720, {0, 30});
  REQUIRE(seen.size() >= 5);
  double widthAbs = 0, worstLength = 0;
  int within = 0, checks = 0;
  for (const auto& s : seen) {
    const auto& m = s.m;
    const double lenErr = (m.length.value - s.gtLength) / s.gtLength;
    WARN("crack " << s.defect << " tilt " << s.tiltDeg << " at " << s.distance << " mm: width " << m.meanWidth.value
                  << " +- " << m.meanWidth.uncertainty << " (gt " << s.gtMean << "), mask width " << m.meanWidthMask.value
                  << ", max " << m.maxWidth.value << " (gt " << s.gtMax << "), length " << m.length.value << " +- "
                  << m.length.uncertainty << " (gt " << s.gtLength << ", " << 100 * lenErr << " %), scale-map length "
                  << m.lengthScaleMap.value << ", end-to-end " << m.endToEnd.value << " (gt " << s.gtEnd << "), rho "
                  << m.reflectance << (m.reflectanceMeasured ? " measured" : " default") << ", px " << m.pixelSizeMm);
    widthAbs += std::abs(m.meanWidth.value - s.gtMean);
    worstLength = std::max(worstLength, std::abs(lenErr));
    for (const auto& [v, g] : {std::pair{m.meanWidth, s.gtMean}, {m.maxWidth, s.gtMax}, {m.length, s.gtLength}, {m.endToEnd, s.gtEnd}}) {
      ++checks;
      within += std::abs(v.value - g) <= v.uncertainty;
    }
  }
  const double mae = widthAbs / seen.size();
  WARN("width MAE " << mae << " mm, worst length error " << 100 * worstLength << " %, within uncertainty " << within << "/"
                    << checks);
  CHECK(mae <= 0.15);
  CHECK(worstLength <= 0.03);
  CHECK(within >= 0.9 * checks);
}
