// The physical minimum size: specks and short crack fragments left out whatever the point count, the rest
// renumbered in order with their points; the area measured on the instance's own plane, tilt or not.
#include "cluster/min_size.h"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <algorithm>
#include <cmath>
#include <random>

using namespace dm;
using Eigen::Vector3f;

namespace {

// A w x h mm patch of points every `step` mm on a plane tilted by `tiltDeg` about x, jittered.
void patch(std::vector<Vector3f>& pts, std::vector<int>& cls, int c, Eigen::Vector3f at, double w, double h, double step,
           double tiltDeg, std::mt19937& rng) {
  std::uniform_real_distribution<float> j(-0.2f, 0.2f);
  const double t = tiltDeg * M_PI / 180;
  for (double y = 0; y < h; y += step)
    for (double x = 0; x < w; x += step) {
      pts.push_back(at + Vector3f(float(x) + j(rng), float(y * std::cos(t)) + j(rng), float(y * std::sin(t)) + j(rng)));
      cls.push_back(c);
    }
}

}  // namespace

TEST_CASE("the minimum size leaves out specks and short cracks in mm, not in points", "[cluster][min_size]") {
  std::mt19937 rng(12);
  std::vector<Vector3f> pts;
  std::vector<int> cls;
  const double voxel = 2.5;
  patch(pts, cls, 2, {0, 0, 0}, 40, 30, voxel, 0, rng);          // spalling 1200 mm²: kept
  patch(pts, cls, 5, {200, 0, 0}, 12.5, 10, voxel, 0, rng);      // damage speck 125 mm²: out
  patch(pts, cls, 6, {400, 0, 0}, 30, 30, voxel, 60, rng);       // leak 900 mm² on a 60-degree plane: kept
  patch(pts, cls, 0, {0, 300, 0}, 120, 2.5, voxel, 0, rng);      // crack 120 mm: kept
  patch(pts, cls, 0, {0, 500, 0}, 20, 2.5, voxel, 0, rng);       // crack fragment 20 mm: out
  cluster::ClusterOptions o;
  o.eps = 3 * voxel;
  auto r = cluster::clusterDefects(pts, cls, o);
  REQUIRE(r.instances.size() == 5);
  for (const auto& inst : r.instances)
    if (inst.cls == 6) CHECK(cluster::coveredAreaMm2(pts, inst, voxel) == Catch::Approx(900).epsilon(0.12));
  const int dropped = cluster::dropBelowMinSize(r, pts, voxel, cluster::MinSize{});
  CHECK(dropped == 2);
  REQUIRE(r.instances.size() == 3);
  std::vector<int> classes;
  for (std::size_t k = 0; k < r.instances.size(); ++k) {
    CHECK(r.instances[k].id == static_cast<int>(k));
    classes.push_back(r.instances[k].cls);
    for (std::uint32_t i : r.instances[k].points) CHECK(r.instanceOf[i] == static_cast<int>(k));
  }
  std::sort(classes.begin(), classes.end());
  CHECK(classes == std::vector<int>{0, 2, 6});
  std::size_t clustered = 0;
  for (int id : r.instanceOf) clustered += id >= 0;
  std::size_t kept = 0;
  for (const auto& inst : r.instances) kept += inst.points.size();
  CHECK(clustered == kept);  // the left-out points belong to no instance
  // Zero keeps everything.
  auto all = cluster::clusterDefects(pts, cls, o);
  CHECK(cluster::dropBelowMinSize(all, pts, voxel, cluster::MinSize{0, 0}) == 0);
  CHECK_THROWS_WITH(cluster::MinSize({-1, 0}).check(), "cluster.min_crack_length_mm must be >= 0");
}
