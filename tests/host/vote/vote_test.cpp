#include "vote/vote.h"

#include <catch2/catch_test_macros.hpp>

#include "support/ci_world.h"
#include "support/gpu.h"
#include "synth/render.h"
#include "synth/synth.h"
#include "synth/trajectory.h"

using namespace dm;
using Eigen::Vector3d;

TEST_CASE("two-stage voting: detection ratio, then a consistent class", "[vote]") {
  std::vector<vote::PointVotes> v(5);
  v[0] = {10, 6, {6, 0, 0, 0, 0, 0, 0, 0, 0}};  // crack in 6 of 10: a crack point
  v[1] = {10, 4, {4, 0, 0, 0, 0, 0, 0, 0, 0}};  // 4 of 10: not a defect point
  v[2] = {10, 8, {4, 0, 4, 0, 0, 0, 0, 0, 0}};  // defect in 8 of 10 but no class reaches 5: dropped
  v[3] = {4, 4, {0, 0, 3, 0, 0, 0, 0, 0, 4}};   // two classes pass: the larger ratio wins
  v[4] = {0, 0, {}};                            // never observed
  const auto l = vote::twoStage(v, 0.5, 0.5);
  CHECK(l.cls == std::vector<int>{0, -1, -1, 8, -1});
  CHECK(l.vd[0] == 0.6f);
  CHECK(l.vc[3] == 1.0f);
  CHECK(vote::twoStage(v, 0.4, 0.4).cls[1] == 0);
}

TEST_CASE("occlusion: a wall point hidden by the pilaster gets no votes from the views it is hidden in",
          "[vote][synth]") {
  const test::CiWorld ci = test::ciWorld(5);
  const auto& [world, poses, sensor] = ci;
  const auto rays = synth::makeRayTable(sensor.rgb, 1);
  // Wall points just left of the pilaster (x = 1100 .. 1300, 200 mm proud) at three heights, and one on it.
  const auto& wall = world.scene.surfaces[0];
  std::vector<iface::vec4> pts;
  for (double t : {250.0, 450.0, 650.0}) {
    const Vector3d p = wall.point(wall.width - 40, t);
    pts.push_back({float(p.x()), float(p.y()), float(p.z()), 1});
  }
  std::vector<synth::RgbFrame> frames;
  std::vector<std::vector<std::uint16_t>> masks;
  std::vector<vote::View> views;
  frames.reserve(poses.size());
  masks.reserve(poses.size());
  for (std::size_t k = 0; k < poses.size(); ++k) {
    frames.push_back(synth::renderRgb(world, sensor, rays, poses[k], 1.0, 1));
    masks.emplace_back(static_cast<std::size_t>(sensor.rgb.width) * sensor.rgb.height, 1);  // every pixel "crack"
    const std::span<const float> exact(frames.back().zbuf.ptr<float>(),
                                       frames.back().zbuf.total());  // exact aligned depth
    views.push_back(test::voteView(sensor, poses[k], static_cast<std::uint32_t>(k), masks.back(), exact));
  }
  const auto votes = vote::countVotes(test::gpuBackend(), pts, {}, {}, views, {});
  int hiddenViews = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vector3d x(pts[i].x, pts[i].y, pts[i].z);
    int inView = 0, visible = 0;
    for (const auto& p : poses) {
      const auto px = sensor.rgb.project(p.apply(x));
      if (!px || !sensor.rgb.inside(*px)) continue;
      ++inView;
      const Vector3d c = p.center();
      const auto hit = world.scene.intersect(c, (x - c).normalized());
      visible += hit && std::abs(hit->distance - (x - c).norm()) < 2;  // the first surface the ray meets is the point's
    }
    INFO("point " << i << ": in " << inView << " views' frustum, visible in " << visible << ", observed "
                  << votes[i].observations);
    CHECK(votes[i].observations == static_cast<std::uint32_t>(visible));
    CHECK(votes[i].anyDefect == votes[i].observations);
    hiddenViews += inView - visible;
  }
  CHECK(hiddenViews > 0);  // the pilaster does hide the points from some views
}
