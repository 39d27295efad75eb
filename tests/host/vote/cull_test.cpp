// The culling grid: every point in one cell, a view's tasks cover whole cells and nothing twice, a view
// looking away or a depth range far from the points selects nothing, and on a wall seen by a walking camera
// the work is a small fraction of points x views.
#include <catch2/catch_test_macros.hpp>
#include <random>
#include <set>

#include "vote/cull.h"

using namespace dm;
using Eigen::Vector3d;

TEST_CASE("cull: a grid over the points and the views' frusta", "[vote][cull]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1);
  std::vector<iface::vec4> pts;
  for (int i = 0; i < 40001; ++i) pts.push_back({6000 * u(rng), 2000 * u(rng), 3 * u(rng), 1});  // a 6 m x 2 m wall
  const vote::PointGrid grid(pts);
  REQUIRE(grid.order().size() == pts.size());
  std::vector<int> seen(pts.size(), 0);
  for (auto i : grid.order()) ++seen[i];
  CHECK(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
  CHECK(grid.cells() > 10);
  geom::Camera cam = geom::Camera::fromFov(640, 360, 80, 51);
  cam.dist = {0.075, -0.065, 0.0006, -0.0004, 0.018, 0, 0, 0};
  const geom::Pose facing = geom::lookAt(Vector3d(3000, 1000, 600), Vector3d(0, 0, -1), Vector3d(0, 1, 0));
  std::vector<iface::VoteTask> tasks;
  const auto covered = grid.cull(vote::viewFrustum(cam, facing, cam.maxRadius2(), std::nullopt), 3, 100, tasks);
  std::set<std::uint32_t> positions;
  for (const auto& t : tasks) {
    CHECK(t.view == 3);
    CHECK(t.count <= 100);
    for (std::uint32_t k = t.first; k < t.first + t.count; ++k) CHECK(positions.insert(k).second);  // nothing twice
  }
  CHECK(positions.size() == covered);
  // Every point the camera sees is covered; the work is a fraction of all points.
  for (std::size_t k = 0; k < grid.order().size(); ++k) {
    const auto& p = pts[grid.order()[k]];
    const auto px = cam.project(facing.apply(Vector3d(p.x, p.y, p.z)));
    if (px && cam.inside(*px)) CHECK(positions.count(static_cast<std::uint32_t>(k)));
  }
  CHECK(covered < pts.size() / 4);
  // Looking away, or measuring depth 2 m behind the wall: nothing.
  tasks.clear();
  const geom::Pose away = geom::lookAt(Vector3d(3000, 1000, 600), Vector3d(0, 0, 1), Vector3d(0, 1, 0));
  CHECK(grid.cull(vote::viewFrustum(cam, away, cam.maxRadius2(), std::nullopt), 0, 100, tasks) == 0);
  const vote::DepthTest far{2500, 2800, 15, 0.02f};
  CHECK(grid.cull(vote::viewFrustum(cam, facing, cam.maxRadius2(), far), 0, 100, tasks) == 0);
  CHECK(tasks.empty());
}
