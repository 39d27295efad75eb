// Direction-aware clustering against the cases of paper 000 §2.5 and the issue: crossing cracks separate,
// junctions and gaps do not fragment a crack, classes never mix, noise is dropped, order does not matter.
#include "cluster/instances.h"

#include <algorithm>
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "cluster/dbscan.h"

using namespace dm::cluster;
using Eigen::Vector3f;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Cloud {
  std::vector<Vector3f> points;
  std::vector<int> cls;
  void add(const Vector3f& p, int c) {
    points.push_back(p);
    cls.push_back(c);
  }
};

// A crack as points every 1.5 mm along a segment on the wall plane z = 0, spread across a 2 mm width.
void crack(Cloud& c, Eigen::Vector2f a, Eigen::Vector2f b, std::mt19937& rng, int cls = 0) {
  std::uniform_real_distribution<float> across(-1.0f, 1.0f);
  std::normal_distribution<float> z(0, 0.3f);
  const Eigen::Vector2f d = (b - a).normalized(), n(-d.y(), d.x());
  const float len = (b - a).norm();
  for (float s = 0; s <= len; s += 1.5f)
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2f p = a + s * d + across(rng) * n;
      c.add(Vector3f(p.x(), p.y(), z(rng)), cls);
    }
}

void blob(Cloud& c, Eigen::Vector2f centre, float radius, std::mt19937& rng, int cls) {
  for (float x = -radius; x <= radius; x += 2)
    for (float y = -radius; y <= radius; y += 2)
      if (x * x + y * y <= radius * radius) c.add(Vector3f(centre.x() + x, centre.y() + y, 0), cls);
  (void)rng;
}

ClusterOptions opts() {
  ClusterOptions o;
  o.eps = 5;
  o.minPts = 5;
  return o;
}

int countClass(const ClusterResult& r, int cls) {
  return static_cast<int>(
      std::count_if(r.instances.begin(), r.instances.end(), [&](const Instance& i) { return i.cls == cls; }));
}

}  // namespace

TEST_CASE("an X of two cracks becomes two instances; plain DBSCAN gives one", "[cluster]") {
  for (double angle : {90.0, 60.0, 45.0}) {
    std::mt19937 rng(1);
    Cloud c;
    const float a = static_cast<float>(angle * kPi / 180);
    crack(c, {-150, 0}, {150, 0}, rng);
    crack(c, {-150 * std::cos(a), -150 * std::sin(a)}, {150 * std::cos(a), 150 * std::sin(a)}, rng);
    INFO("crossing at " << angle << " degrees");
    CHECK(dbscan(c.points, {5, 5}).clusters == 1);
    const ClusterResult r = clusterDefects(c.points, c.cls, opts());
    REQUIRE(r.instances.size() == 2);
    // Each instance is one of the lines: its main axis along one crack.
    for (const Instance& i : r.instances) {
      const Eigen::Vector3d ax = i.axes.col(0);
      const double toFirst = std::abs(ax.x()), toSecond = std::abs(ax.x() * std::cos(a) + ax.y() * std::sin(a));
      CHECK(std::max(toFirst, toSecond) > std::cos(10 * kPi / 180));
      CHECK(i.extent.x() > 250);
    }
  }
}

TEST_CASE("a T junction becomes two instances", "[cluster]") {
  std::mt19937 rng(2);
  Cloud c;
  crack(c, {-150, 0}, {150, 0}, rng);
  crack(c, {20, 0}, {20, 200}, rng);
  const ClusterResult r = clusterDefects(c.points, c.cls, opts());
  REQUIRE(r.instances.size() == 2);
  CHECK(std::abs(r.instances[0].extent.x() - r.instances[1].extent.x()) > 50);  // bar 300 mm, stem 200 mm
}

TEST_CASE("one crack with a short gap stays one; two parallel cracks 3 eps apart stay two", "[cluster]") {
  std::mt19937 rng(3);
  Cloud gap;
  crack(gap, {-200, 0}, {-10, 2}, rng);
  crack(gap, {12, 2}, {200, 5}, rng);  // a 22 mm gap: more than eps, less than the remerge distance
  CHECK(dbscan(gap.points, {5, 5}).clusters == 2);
  CHECK(clusterDefects(gap.points, gap.cls, opts()).instances.size() == 1);

  Cloud parallel;
  crack(parallel, {-200, 0}, {200, 0}, rng);
  crack(parallel, {-200, 15}, {200, 15}, rng);  // 15 mm = 3 eps apart
  CHECK(clusterDefects(parallel.points, parallel.cls, opts()).instances.size() == 2);
}

TEST_CASE("a spalling blob with a crack running out of it gives one instance per class", "[cluster]") {
  std::mt19937 rng(4);
  Cloud c;
  blob(c, {0, 0}, 60, rng, 2);
  crack(c, {0, 0}, {250, 30}, rng, 0);  // starts inside the blob
  const ClusterResult r = clusterDefects(c.points, c.cls, opts());
  CHECK(countClass(r, 2) == 1);
  CHECK(countClass(r, 0) == 1);
  for (const Instance& i : r.instances)
    for (auto m : i.points) CHECK(c.cls[m] == i.cls);
}

TEST_CASE("noise points are dropped and unlabelled points ignored", "[cluster]") {
  std::mt19937 rng(5);
  Cloud c;
  crack(c, {-100, 0}, {100, 0}, rng);
  std::uniform_real_distribution<float> far(300, 2000);
  for (int k = 0; k < 40; ++k) c.add(Vector3f(far(rng), far(rng), far(rng)), 0);  // isolated
  for (int k = 0; k < 40; ++k) c.add(Vector3f(0, 1, 0), -1);                      // not defect points
  const ClusterResult r = clusterDefects(c.points, c.cls, opts());
  REQUIRE(r.instances.size() == 1);
  for (std::size_t i = c.points.size() - 80; i < c.points.size(); ++i) CHECK(r.instanceOf[i] == -1);
}

TEST_CASE("instances do not depend on the input order", "[cluster]") {
  std::mt19937 rng(6);
  Cloud c;
  crack(c, {-150, 0}, {150, 0}, rng);
  crack(c, {0, -150}, {0, 150}, rng);
  crack(c, {300, 0}, {300, 200}, rng);
  blob(c, {-300, -300}, 40, rng, 8);
  const ClusterResult a = clusterDefects(c.points, c.cls, opts());
  std::vector<std::size_t> perm(c.points.size());
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), rng);
  Cloud s;
  for (std::size_t k : perm) s.add(c.points[k], c.cls[k]);
  const ClusterResult b = clusterDefects(s.points, s.cls, opts());
  REQUIRE(a.instances.size() == b.instances.size());
  CHECK(a.instances.size() == 4);
  for (std::size_t i = 0; i < a.instances.size(); ++i) {
    std::set<std::size_t> ma(a.instances[i].points.begin(), a.instances[i].points.end()), mb;
    for (auto m : b.instances[i].points) mb.insert(perm[m]);
    CHECK(ma == mb);
    CHECK(a.instances[i].cls == b.instances[i].cls);
    CHECK((a.instances[i].centroid - b.instances[i].centroid).norm() < 1e-6);
  }
}

TEST_CASE("defaults come from the point spacing; bad options are refused", "[cluster]") {
  std::mt19937 rng(7);
  Cloud c;
  crack(c, {-100, 0}, {100, 0}, rng);
  const ClusterResult r = clusterDefects(c.points, c.cls, ClusterOptions{});
  CHECK(r.eps > 0.5);
  CHECK(r.eps < 5);
  CHECK(r.instances.size() == 1);
  CHECK_THROWS_AS(dbscan(c.points, {0, 5}), std::invalid_argument);
  CHECK_THROWS_AS(clusterDefects(c.points, {0, 1}, opts()), std::invalid_argument);
}

TEST_CASE("a curving crack stays one instance", "[cluster]") {
  std::mt19937 rng(8);
  Cloud c;
  std::uniform_real_distribution<float> across(-1.0f, 1.0f);
  const float R = 250;
  for (float a = 0; a < 1.6f; a += 1.5f / R)  // a quarter circle, 400 mm long: its direction turns 90 degrees
    for (int k = 0; k < 2; ++k) {
      const float r = R + across(rng);
      c.add(Vector3f(r * std::cos(a), r * std::sin(a), 0), 0);
    }
  CHECK(clusterDefects(c.points, c.cls, opts()).instances.size() == 1);
}

#include "synth/defects.h"

TEST_CASE("the synthetic abutment's cracks cluster into their ground-truth instances", "[cluster][synth]") {
  // Points where a detector's dilated mask puts them: along each GT crack, a band max(width, 3 mm) wide.
  using dm::synth::Defect;
  int exactGroups = 0, groups = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    std::mt19937_64 rng(seed);
    const auto scene = dm::synth::makeScene("abutment");
    const auto defects = dm::synth::generateDefects(scene, dm::synth::defaultPlan("abutment"), rng);
    std::mt19937 jr(static_cast<unsigned>(seed));
    std::uniform_real_distribution<float> u(-0.5f, 0.5f);
    std::map<int, std::vector<const Defect*>> byGroup;
    int solo = 0;
    for (const Defect& d : defects)
      if (d.isCrack()) byGroup[d.group >= 0 ? d.group : 1000 + solo++].push_back(&d);
    for (const auto& [g, members] : byGroup) {
      Cloud c;
      for (const Defect* d : members) {
        const auto& surf = scene.surfaces[d->surface];
        for (std::size_t i = 0; i + 1 < d->points.size(); ++i) {
          const Eigen::Vector2d a = d->points[i], b = d->points[i + 1];
          const Eigen::Vector2d t = (b - a).normalized(), n(-t.y(), t.x());
          const double band = std::max(3.0, d->widths[i]);
          for (double s = 0; s < (b - a).norm(); s += 1.0) {
            const Eigen::Vector2d q = a + s * t + band * u(jr) * n;
            c.add(surf.point(q.x(), q.y()).cast<float>(), 0);
          }
        }
      }
      ClusterOptions o;
      o.eps = 4;
      const ClusterResult r = clusterDefects(c.points, c.cls, o);
      const std::string shape = members.front()->shape;
      INFO("seed " << seed << " group " << g << " (" << shape << ", " << members.size() << " cracks) -> "
                   << r.instances.size());
      ++groups;
      exactGroups += r.instances.size() == members.size();
      // A branch leaving at under the split angle may stay with its parent; no group is cut into more than
      // one extra piece, and nearly all come out exact (35 of 36 when this was written).
      CHECK(r.instances.size() >= (shape == "branch" ? 1u : members.size()));
      CHECK(r.instances.size() <= members.size() + 1);
    }
  }
  INFO(exactGroups << " of " << groups << " crack groups exact");
  CHECK(exactGroups >= groups - 2);
}

TEST_CASE("splitting moves the parts' points into new instances and leaves the rest, both described again", "[cluster]") {
  // One instance holding a crack along x and its branch along y (the clustering kept them together).
  std::vector<Vector3f> pts;
  ClusterResult in;
  in.instances.resize(1);
  in.instances[0].cls = 0;
  for (int i = 0; i < 100; ++i) pts.emplace_back(3.0f * i, 0, 0);
  for (int i = 1; i <= 40; ++i) pts.emplace_back(150, 3.0f * i, 0);
  for (std::uint32_t i = 0; i < pts.size(); ++i) in.instances[0].points.push_back(i);
  in.instanceOf.assign(pts.size(), 0);
  describe(in.instances[0], pts);
  std::vector<std::size_t> branch;
  for (std::size_t i = 100; i < 140; ++i) branch.push_back(i);
  branch.push_back(100);  // listed twice: taken once
  const ClusterResult out = splitInstances(in, pts, {{0, branch}});
  REQUIRE(out.instances.size() == 2);
  CHECK(out.instances[0].points.size() == 100);
  CHECK(out.instances[1].points.size() == 40);
  CHECK(out.instances[1].id == 1);
  CHECK(out.instances[1].cls == 0);
  CHECK(out.instanceOf[120] == 1);
  CHECK(out.instanceOf[50] == 0);
  // Each described from its own points: the crack along x, the branch along y.
  CHECK(std::abs(out.instances[0].axes.col(0).x()) > 0.99);
  CHECK(std::abs(out.instances[1].axes.col(0).y()) > 0.99);
  CHECK(std::abs(out.instances[0].centroid.y()) < 1e-6);
}
