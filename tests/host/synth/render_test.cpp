// The renderer against geometry: depth within the noise model, ground truth landing on rendered pixels, and
// the partial darkening of a crack thinner than a pixel.
#include "synth/render.h"

#include <catch2/catch_test_macros.hpp>
#include <cmath>

#include "synth/synth.h"
#include "synth/trajectory.h"

using namespace dm;
using namespace dm::synth;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

struct CiScene {
  World world;
  std::vector<geom::Pose> poses;
  Sensor sensor;
};

CiScene ciScene(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Scene sc = makeScene("ci");
  auto defects = generateDefects(sc, defaultPlan("ci"), rng);
  TrajectoryOptions to;
  auto poses = makeTrajectory(sc, to, rng);
  SynthOptions so = withPresetDefaults(SynthOptions{});
  return {World(std::move(sc), std::move(defects), seed), std::move(poses), makeSensor(so)};
}

}  // namespace

TEST_CASE("rendered depth matches the geometry within the noise model", "[synth][render]") {
  const CiScene s = ciScene(21);
  const RayTable rays = makeRayTable(s.sensor.depth, 2);
  const auto& nz = s.sensor.noise;
  for (int frame : {1, 7}) {
    const cv::Mat depth = renderDepth(s.world, s.sensor, rays, s.poses[frame], 99 + frame);
    const geom::Pose toDepth = s.sensor.depthToRgb.inverse() * s.poses[frame];
    double sum = 0, sumSq = 0;
    int n = 0, outliers = 0, valid = 0;
    for (int v = 1; v < depth.rows - 1; v += 2)
      for (int u = 1; u < depth.cols - 1; u += 2) {
        const int d = depth.at<std::uint16_t>(v, u);
        if (!d) continue;
        ++valid;
        const double z = trueDepthAt(s.world, s.sensor.depth, toDepth, u, v);
        // Skip depth edges (neighbours on another surface or far apart): mixed pixels are expected there.
        double lo = 1e9, hi = 0;
        for (auto [du, dv] : {std::pair{-1, 0}, std::pair{1, 0}, std::pair{0, -1}, std::pair{0, 1}}) {
          const double zn = trueDepthAt(s.world, s.sensor.depth, toDepth, u + du, v + dv);
          lo = std::min(lo, zn);
          hi = std::max(hi, zn);
        }
        if (z <= 0 || lo <= 0 || hi - lo > 15) continue;
        const double r = (d - z) / (nz.baseMm + nz.relative * z);
        sum += r;
        sumSq += r * r;
        ++n;
        outliers += std::abs(r) > 4.5;
      }
    REQUIRE(n > 1000);
    const double mean = sum / n, sd = std::sqrt(sumSq / n - mean * mean);
    INFO("frame " << frame << ": " << n << " pixels, normalised residual mean " << mean << " sd " << sd << ", "
                  << outliers << " beyond 4.5 sigma, " << valid << " valid");
    CHECK(std::abs(mean) < 0.1);
    CHECK(sd > 0.85);  // the noise is there (mm quantisation adds a little)
    CHECK(sd < 1.2);
    CHECK(outliers <= n / 1000 + 2);
  }
}

TEST_CASE("ground-truth defects projected through the poses land on their rendered pixels", "[synth][render]") {
  const CiScene s = ciScene(22);
  const RayTable rays = makeRayTable(s.sensor.rgb, 1);
  int tested = 0, landed = 0;
  for (int frame : {1, 4, 10, 13}) {
    const RgbFrame f = renderRgb(s.world, s.sensor, rays, s.poses[frame], 1.0, 5);
    for (const Defect& d : s.world.defects) {
      const Surface& surf = s.world.scene.surfaces[d.surface];
      std::vector<Vector2d> pts = d.points;
      if (!d.isCrack()) pts = {0.5 * (d.lo + d.hi)};  // polygon centroids are inside these star shapes
      for (const Vector2d& st : pts) {
        if (!d.contains(st) && !d.isCrack()) continue;
        const Vector3d pc = s.poses[frame].apply(surf.point(st.x(), st.y()));
        const auto px = s.sensor.rgb.project(pc);
        if (!px || !s.sensor.rgb.inside(*px, 2)) continue;
        const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
        if (std::abs(f.zbuf.at<float>(v, u) - pc.z()) > 5) continue;  // hidden in this view
        ++tested;
        bool hit = false;
        for (int dv = -1; dv <= 1; ++dv)
          for (int du = -1; du <= 1; ++du) hit |= f.instance.at<std::uint16_t>(v + dv, u + du) == d.id + 1;
        landed += hit;
      }
    }
  }
  INFO(landed << " of " << tested << " ground-truth points landed on their defect's pixels");
  REQUIRE(tested > 200);
  CHECK(landed >= 0.97 * tested);
}

TEST_CASE("a crack thinner than a pixel darkens its pixels by its coverage", "[synth][render]") {
  // A fronto-parallel wall 600 mm away and a straight 0.3 mm crack tilted a few degrees (so the sub-sample
  // phase varies from row to row). Along a row the darkening sums to coverage * (1 - reflectance), with
  // coverage = width / pixel footprint. The reference render has the same crack at zero width, so both
  // renders are supersampled alike and the texture cancels.
  Scene sc;
  sc.preset = "test";
  Surface wall;
  wall.origin = Vector3d(-2000, -2000, 0);
  wall.u = Vector3d::UnitX();
  wall.v = Vector3d::UnitY();
  wall.width = wall.height = 4000;
  sc.surfaces.push_back(wall);
  auto crackOf = [](double width) {
    Defect d;
    d.cls = 0;
    d.points = {{1990, 1850}, {2016, 2150}};
    d.widths = {width, width};
    d.reflectance = {0.3, 0.3};  // this test's own crack interior
    measure(d);
    return std::vector<Defect>{d};
  };
  Sensor sensor = femtoBoltLike(768, 432, 64, 64);
  sensor.rgb.dist = {};  // keep the footprint uniform
  const geom::Pose pose = geom::lookAt(Vector3d(0, 0, 600), Vector3d(0, 0, -1), Vector3d(0, 1, 0));
  const RayTable rays = makeRayTable(sensor.rgb, 1);
  const World with(sc, crackOf(0.3), 4), without(sc, crackOf(1e-9), 4);
  const RgbFrame a = renderRgb(with, sensor, rays, pose, 1.0, 1, true);
  const RgbFrame b = renderRgb(without, sensor, rays, pose, 1.0, 1, true);
  const double footprint = 600.0 / sensor.rgb.fx;              // mm per pixel on the wall
  const double dirCos = (Vector2d(26, 300).normalized()).y();  // a row cuts the crack at width / cos
  const double expected = 0.3 / dirCos / footprint * (1 - 0.3);
  double total = 0;
  int rows = 0;
  for (int v = 216 - 80; v <= 216 + 80; ++v) {
    double row = 0;
    for (int u = 384 - 30; u <= 384 + 30; ++u)
      row += 1.0 - a.linear.at<cv::Vec3f>(v, u)[1] / b.linear.at<cv::Vec3f>(v, u)[1];
    total += row;
    ++rows;
  }
  const double measured = total / rows;
  INFO("darkening per row " << measured << ", expected " << expected << " (pixel footprint " << footprint << " mm)");
  CHECK(std::abs(measured - expected) < 0.03 * expected);
}
