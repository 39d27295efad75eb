// An area defect's fragments (cluster/area_fragments.h) on a wall drawn as points on a 3 mm lattice: a spalling
// with a hole, a piece of it 15 mm beyond its edge and one in its hole join it; a piece 80 mm beyond, a rebar
// exposure at its edge, a crack beside it and a second spalling along its edge an eighth of its size stay apart.
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <functional>

#include "cluster/area_fragments.h"

using namespace dm;

namespace {

struct Wall {
  std::vector<Eigen::Vector3f> points;
  cluster::ClusterResult clusters;
  // Adds an instance of class `cls`: the lattice points where `in` holds (x, y in mm on the plane z = 0).
  int add(int cls, const std::function<bool(double, double)>& in, double x0, double x1, double y0, double y1) {
    cluster::Instance inst;
    inst.cls = cls;
    for (double x = x0; x <= x1; x += 3)
      for (double y = y0; y <= y1; y += 3)
        if (in(x, y)) {
          inst.points.push_back(static_cast<std::uint32_t>(points.size()));
          points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
        }
    inst.id = static_cast<int>(clusters.instances.size());
    clusters.instances.push_back(std::move(inst));
    return clusters.instances.back().id;
  }
  void finish() {
    clusters.instanceOf.assign(points.size(), -1);
    for (auto& inst : clusters.instances) {
      cluster::describe(inst, points);
      for (auto p : inst.points) clusters.instanceOf[p] = inst.id;
    }
  }
};

}  // namespace

TEST_CASE("an area defect's fragments beside it or in its hole join it; other defects stay apart", "[cluster]") {
  constexpr int kSpalling = 2, kRebar = 3, kCrack = 0;
  Wall w;
  // The spalling: a disc of radius 150 mm with a hole of radius 40 mm at (40, 0).
  const int host = w.add(kSpalling, [](double x, double y) { return std::hypot(x, y) <= 150 && std::hypot(x - 40, y) > 40; },
                         -150, 150, -150, 150);
  // 15 mm beyond its edge on the right (x from 165), 60 mm tall.
  const int beside = w.add(kSpalling, [](double, double) { return true; }, 165, 180, -30, 30);
  // In its hole.
  const int inHole = w.add(kSpalling, [](double x, double y) { return std::hypot(x - 40, y) <= 15; }, 25, 55, -15, 15);
  // 80 mm beyond its edge on the left.
  const int far = w.add(kSpalling, [](double, double) { return true; }, -245, -230, -30, 30);
  // A rebar exposure and a crack at its edge (below it).
  const int rebar = w.add(kRebar, [](double, double) { return true; }, -20, 20, -175, -160);
  const int crack = w.add(kCrack, [](double, double) { return true; }, 110, 200, -140, -138);
  // A second spalling along its upper edge, 8-25 mm beyond it, an eighth of its size: two spallings, not one.
  const int large = w.add(kSpalling,
                          [](double x, double y) {
                            const double r = std::hypot(x, y), a = std::atan2(y, x) * 180 / M_PI;
                            return r >= 158 && r <= 175 && (a >= 30 || a <= -160);
                          },
                          -180, 180, -70, 180);
  REQUIRE(w.clusters.instances[large].points.size() * cluster::kFragmentSizeRatio > w.clusters.instances[host].points.size());
  w.finish();
  int joined = -1;
  const auto out = cluster::joinAreaFragments(w.clusters, w.points, 3.0, &joined);
  CHECK(joined == 2);
  REQUIRE(out.instances.size() == w.clusters.instances.size() - 2);
  // Where each instance's first point went.
  auto now = [&](int k) { return out.instanceOf[w.clusters.instances[k].points.front()]; };
  CHECK(now(beside) == now(host));
  CHECK(now(inHole) == now(host));
  for (int k : {far, rebar, crack, large}) {
    INFO("instance " << k);
    CHECK(now(k) != now(host));
    CHECK(out.instances[now(k)].points == w.clusters.instances[k].points);
  }
  CHECK(out.instances[now(host)].points.size() == w.clusters.instances[host].points.size() +
                                                      w.clusters.instances[beside].points.size() +
                                                      w.clusters.instances[inHole].points.size());
  // In the order of class, then smallest point; ids the order.
  for (std::size_t i = 0; i < out.instances.size(); ++i) {
    CHECK(out.instances[i].id == static_cast<int>(i));
    if (i > 0)
      CHECK(std::pair{out.instances[i - 1].cls, out.instances[i - 1].points.front()} <
            std::pair{out.instances[i].cls, out.instances[i].points.front()});
  }
  // Nothing to join: the input back.
  const auto again = cluster::joinAreaFragments(out, w.points, 3.0, &joined);
  CHECK(joined == 0);
  CHECK(again.instances.size() == out.instances.size());
}
