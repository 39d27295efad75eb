// Area measurement against ground truth: every area defect of the `ci` world seen whole from 50-70 cm at
// tilts up to 70 degrees, with its ground-truth region (the renderer's instance mask), depth from the
// ToF-like sensor aligned on the GPU; the same measurement on the reference kernels agrees.
#include <catch2/catch_test_macros.hpp>

#include "quantify/area.h"
#include "scale/align.h"
#include "support/ci_world.h"
#include "support/gpu.h"
#include "support/view_rig.h"
#include "synth/render.h"

using namespace dm;
using Eigen::Vector3d;

TEST_CASE("defect areas against ground truth up to 70 degrees, GPU and reference alike", "[quantify][area][synth]") {
  auto ci = test::ciWorld(5);
  const auto rig = test::viewRig(1280, 720);
  const auto& sensor = rig.sensor;
  const auto& rgbRays = rig.rgbRays;
  const auto& depthRays = rig.depthRays;
  scale::Aligner aligner(test::gpuBackend(), sensor.depth, sensor.rgb, sensor.depthToRgb, 1.0);
  int k = 0, checked = 0, within = 0, checks = 0;
  double worst45 = 0, worst70 = 0, worstFlat0 = 0, flat45 = 0;
  for (const auto& d : ci.world.defects) {
    if (d.cls == 0) continue;
    const auto& s = ci.world.scene.surfaces[d.surface];
    const Eigen::Vector2d mid = 0.5 * (d.lo + d.hi);
    const Vector3d c = s.point(mid.x(), mid.y());
    for (double tilt : {0.0, 30.0, 45.0, 60.0, 70.0}) {
      const double dist = 500 + 200 * ((k++ * 37) % 100) / 100.0;
      const geom::Pose pose = test::facing(s, c, tilt, dist);
      const auto frame = synth::renderRgb(ci.world, sensor, rgbRays, pose, 1.0, 7 + k);
      // Whole in view and unoccluded: every outline vertex inside the image and on the visible surface.
      bool whole = true;
      for (const auto& p : d.points) {
        const Vector3d pc = pose.apply(s.point(p.x(), p.y()));
        const auto px = sensor.rgb.project(pc);
        if (!px || !sensor.rgb.inside(*px, 3)) {
          whole = false;
          break;
        }
        const float z = frame.zbuf.at<float>(int(std::lround(px->y())), int(std::lround(px->x())));
        whole &= std::abs(z - pc.z()) < 5;
      }
      if (!whole) continue;
      const cv::Mat region = frame.instance == d.id + 1;
      if (cv::countNonZero(region) < 400) continue;
      if (cv::countNonZero(region.row(0)) + cv::countNonZero(region.row(region.rows - 1)) +
              cv::countNonZero(region.col(0)) + cv::countNonZero(region.col(region.cols - 1)) >
          0)
        continue;
      const cv::Mat depth = synth::renderDepth(ci.world, sensor, depthRays, pose, 3 + k);
      const auto al = aligner.align(std::span<const std::uint16_t>(depth.ptr<std::uint16_t>(), depth.total()));
      const auto m = quantify::measureArea(test::gpuBackend(), region, sensor.rgb, al.depth, al.sx, al.sy, al.area);
      const auto r = quantify::measureArea(test::refBackend(), region, sensor.rgb, al.depth, al.sx, al.sy, al.area);
      CHECK(std::abs(m.area.value - r.area.value) <= 1e-4 * r.area.value);
      CHECK(m.pixels == r.pixels);
      const double gt = d.area;
      const double err = (m.area.value - gt) / gt, flat = (m.areaScaleMap.value - gt) / gt;
      WARN("defect " << d.id << " (class " << d.cls << ") tilt " << tilt << ": area " << m.area.value << " +- "
                     << m.area.uncertainty << " (gt " << gt << ", " << 100 * err << " %), sx*sy " << m.areaScaleMap.value
                     << " (" << 100 * flat << " %), " << m.pixels << " px (" << m.validPixels << " with a footprint), extent " << m.length.value << " x "
                     << m.width.value);
      ++checked;
      ++checks;
      within += std::abs(m.area.value - gt) <= m.area.uncertainty;
      if (tilt <= 45) worst45 = std::max(worst45, std::abs(err));
      worst70 = std::max(worst70, std::abs(err));
      if (tilt == 0) worstFlat0 = std::max(worstFlat0, std::abs(flat));
      if (tilt == 45) flat45 = std::min(flat45, flat);
    }
  }
  WARN("worst tilt-aware area error: " << 100 * worst45 << " % up to 45 deg, " << 100 * worst70 << " % up to 70 deg; sx*sy "
                                       << 100 * worstFlat0 << " % frontal, " << 100 * flat45 << " % at 45 deg; within "
                                       << within << "/" << checks);
  REQUIRE(checked >= 15);
  CHECK(worst45 <= 0.02);
  CHECK(worst70 <= 0.02);
  CHECK(worstFlat0 <= 0.02);
  CHECK(within >= 0.9 * checks);
}
