// Area measurement against ground truth: every area defect of the `ci` world seen whole from 50-70 cm at
// tilts up to 70 degrees, with its ground-truth region (the renderer's instance mask), depth from the
// ToF-like sensor aligned on the GPU; the same measurement on the reference kernels agrees.
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <optional>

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

// A defect on a footing's top a few centimetres from the wall it meets, seen from above at 50-65 degrees: the
// footprint map's chords (four depth pixels) reach up the wall there, and its footprint came out up to a third
// low (the ci scene's footing spalling: 20 % low over the region at 62 degrees). The region's own plane replaces
// the pixels the map gets wrong. Truth: the area of the plane under the region's pixels, from the true pose.
TEST_CASE("a region beside a concave corner: its area from its own plane where the footprint map reaches the other face",
          "[quantify][area][synth]") {
  auto ci = test::ciWorld(5);
  const auto rig = test::viewRig(1280, 720);
  const auto& sensor = rig.sensor;
  scale::Aligner aligner(test::refBackend(), sensor.depth, sensor.rgb, sensor.depthToRgb, 1.0);
  const synth::Surface* top = nullptr;
  for (const auto& s : ci.world.scene.surfaces)
    if (s.name == "footing-top") top = &s;
  REQUIRE(top);
  // The wall meets the top at t = height (v points away from the wall... or towards it): find the edge whose
  // neighbour is a wall by the surface's extent: the test region is 20-70 mm from the t = 0 or t = height edge,
  // whichever lies against the wall (the one nearer z = 0).
  const bool wallAtT0 = std::abs(top->point(0, 0).z()) < std::abs(top->point(0, top->height).z());
  int k = 0;
  for (double incidence : {50.0, 58.0, 65.0}) {
    const double s0 = 1800 + 100 * k, t0 = wallAtT0 ? 20 : top->height - 70;
    const Vector3d centre = top->point(s0 + 30, t0 + 25);
    // From above and in front: the view axis turned from the top's normal towards the open side.
    const Vector3d away = (top->point(s0, wallAtT0 ? top->height : 0) - top->point(s0, wallAtT0 ? 0 : top->height)).normalized();
    const Vector3d dir = (std::cos(incidence * M_PI / 180) * top->normal() + std::sin(incidence * M_PI / 180) * away).normalized();
    const geom::Pose pose = geom::lookAt(centre + dir * (650 + 60 * k), -dir, Vector3d(0, 1, 0).cross(dir).norm() > 0.1 ? Vector3d(0, 1, 0) : Vector3d(0, 0, 1));
    ++k;
    const auto frame = synth::renderRgb(ci.world, sensor, rig.rgbRays, pose, 1.0, 11 + k);
    const cv::Mat depth = synth::renderDepth(ci.world, sensor, rig.depthRays, pose, 5 + k);
    const auto al = aligner.align(std::span<const std::uint16_t>(depth.ptr<std::uint16_t>(), depth.total()));
    // The region: pixels whose centre's ray meets the top inside the 60 x 50 mm rectangle, unoccluded; the truth
    // the area of the top under each of them (its four corners' rays on the plane).
    const geom::Pose inv = pose.inverse();
    auto onTop = [&](double u, double v) -> std::optional<Vector3d> {
      const auto r = sensor.rgb.unproject({u, v});
      if (!r) return std::nullopt;
      const Vector3d o = inv.t, d = inv.R * *r;
      const double den = d.dot(top->normal());
      if (std::abs(den) < 1e-9) return std::nullopt;
      return o + d * ((top->origin - o).dot(top->normal()) / den);
    };
    cv::Mat region = cv::Mat::zeros(sensor.rgb.height, sensor.rgb.width, CV_8U);
    double truth = 0;
    int inRect = 0;
    for (int y = 0; y < region.rows; ++y)
      for (int x = 0; x < region.cols; ++x) {
        const auto p = onTop(x, y);
        if (!p) continue;
        const double s = (*p - top->origin).dot(top->u), t = (*p - top->origin).dot(top->v);
        if (s < s0 || s > s0 + 60 || t < t0 || t > t0 + 50) continue;
        ++inRect;
        if (std::abs(frame.zbuf.at<float>(y, x) - pose.apply(*p).z()) > 2) continue;
        const auto a = onTop(x - 0.5, y - 0.5), b = onTop(x + 0.5, y - 0.5), c = onTop(x - 0.5, y + 0.5), d = onTop(x + 0.5, y + 0.5);
        REQUIRE((a && b && c && d));
        truth += 0.5 * ((*b - *a).cross(*c - *a).norm() + (*b - *d).cross(*c - *d).norm());
        region.at<uchar>(y, x) = 255;
      }
    {
      const auto pc = pose.apply(centre);
      const auto px = sensor.rgb.project(pc);
      INFO("centre in camera " << pc.transpose() << " px " << (px ? px->transpose() : Eigen::Vector2d(-1, -1)).transpose()
                               << " zbuf " << double(px && sensor.rgb.inside(*px) ? frame.zbuf.at<float>(int(px->y()), int(px->x())) : -1.0f) << " surf " << int(frame.surface.at<std::uint8_t>(int(px->y()), int(px->x()))) << " inrect " << inRect);
      REQUIRE(cv::countNonZero(region) > 400);
    }
    quantify::AreaOptions mapOnly;
    mapOnly.planeFootprint = false;
    const auto m = quantify::measureArea(test::refBackend(), region, sensor.rgb, al.depth, al.sx, al.sy, al.area);
    const auto g = quantify::measureArea(test::gpuBackend(), region, sensor.rgb, al.depth, al.sx, al.sy, al.area);
    const auto map = quantify::measureArea(test::refBackend(), region, sensor.rgb, al.depth, al.sx, al.sy, al.area, mapOnly);
    const double err = m.area.value / truth - 1, mapErr = map.area.value / truth - 1;
    WARN("incidence " << incidence << ": " << cv::countNonZero(region) << " px, truth " << truth << " mm2; with the region's plane "
                      << 100 * err << " %, the map alone " << 100 * mapErr << " % (plane RMS " << m.planeRmsMm << " mm)");
    CHECK(m.footprintFromPlane);
    CHECK(std::abs(err) <= 0.03);
    CHECK(std::abs(err) < std::abs(mapErr));
    CHECK(map.areaFootprintMap == Catch::Approx(m.areaFootprintMap));
    CHECK(g.area.value == Catch::Approx(m.area.value).epsilon(1e-4));
  }
}
