#include "synth/defects.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>
#include <set>

using namespace dm::synth;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

TEST_CASE("crack measurements are exact for a known polyline", "[synth][defects]") {
  Defect d;
  d.cls = 0;
  d.points = {{0, 0}, {30, 40}, {30, 100}};  // 50 + 60 mm
  d.widths = {1.0, 3.0, 1.0};
  measure(d);
  CHECK_THAT(d.length, WithinAbs(110, 1e-12));
  CHECK_THAT(d.endToEnd, WithinAbs(std::hypot(30, 100), 1e-12));
  CHECK_THAT(d.area, WithinAbs(50 * 2.0 + 60 * 2.0, 1e-12));
  CHECK_THAT(d.meanWidth, WithinAbs(2.0, 1e-12));
  CHECK(d.maxWidth == 3.0);
  CHECK(d.contains({15, 20}));
  CHECK(d.contains({30.9, 60}));  // half width at t=60 is about 1.17
  CHECK_FALSE(d.contains({32, 60}));
  CHECK_FALSE(d.contains({-0.3, -0.4}));  // no cap beyond the first end
}

TEST_CASE("polygon area is the shoelace area and orientation is normalised", "[synth][defects]") {
  Defect d;
  d.cls = 2;
  d.points = {{0, 0}, {0, 20}, {10, 20}, {10, 0}};  // clockwise
  measure(d);
  CHECK_THAT(d.area, WithinAbs(200, 1e-12));
  CHECK(d.contains({5, 5}));
  CHECK_FALSE(d.contains({11, 5}));
}

TEST_CASE("generated defects lie on their surface, clear of its openings", "[synth][defects]") {
  // The diaphragm's end wall has a duct opening inside its inspected band: a crack across it would be measured
  // over the hole. Every 2 mm of a crack's polyline and every vertex and interior sample of an area defect on
  // the surface, over many seeds.
  const Scene sc = makeScene("diaphragm");
  int checked = 0;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    std::mt19937_64 rng(seed);
    for (const auto& d : generateDefects(sc, defaultPlan("diaphragm"), rng)) {
      const Surface& f = sc.surfaces[d.surface];
      INFO("seed " << seed << " defect " << d.id << " class " << d.cls);
      std::vector<Eigen::Vector2d> at = d.points;
      if (d.isCrack()) {
        for (std::size_t i = 1; i < d.points.size(); ++i)
          for (double t = 0; t < 1; t += 2.0 / std::max(2.0, (d.points[i] - d.points[i - 1]).norm()))
            at.push_back(d.points[i - 1] + t * (d.points[i] - d.points[i - 1]));
      } else {
        for (double y = d.lo.y(); y <= d.hi.y(); y += 5)
          for (double x = d.lo.x(); x <= d.hi.x(); x += 5)
            if (d.contains({x, y})) at.emplace_back(x, y);
      }
      bool onSurface = true;
      for (const auto& q : at) onSurface &= f.contains(q.x(), q.y());
      CHECK(onSurface);
      ++checked;
    }
  }
  CHECK(checked > 40 * 20);
}

TEST_CASE("generated defects cover all nine classes, lie in the inspected bands and do not overlap",
          "[synth][defects]") {
  for (const char* preset : {"abutment", "diaphragm", "ci"}) {
    const Scene sc = makeScene(preset);
    std::mt19937_64 rng(11);
    const auto defects = generateDefects(sc, defaultPlan(preset), rng);
    std::set<int> classes;
    int crossings = 0;
    for (const auto& d : defects) {
      INFO(preset << " defect " << d.id << " class " << d.cls);
      classes.insert(d.cls);
      crossings += d.shape == "x";
      bool inBand = false;
      for (const auto& b : sc.inspected)
        inBand |= b.surface == d.surface && d.lo.x() >= b.s0 - 1e-9 && d.hi.x() <= b.s1 + 1e-9 &&
                  d.lo.y() >= b.t0 - 1e-9 && d.hi.y() <= b.t1 + 1e-9;
      CHECK(inBand);
      if (d.isCrack()) {
        CHECK(d.maxWidth <= 5.0);
        for (double w : d.widths) CHECK(w >= 0.1);
      } else {
        CHECK(d.area >= 10.0 * 0.999);
        CHECK(d.area <= 1e6 * 1.001);
      }
    }
    CHECK(classes.size() == 9);
    CHECK(crossings >= 2);  // at least one X: two cracks
    for (std::size_t i = 0; i < defects.size(); ++i)
      for (std::size_t j = i + 1; j < defects.size(); ++j) {
        const auto &a = defects[i], &b = defects[j];
        if (a.surface != b.surface || (a.group >= 0 && a.group == b.group)) continue;
        const bool apart = a.hi.x() < b.lo.x() || b.hi.x() < a.lo.x() || a.hi.y() < b.lo.y() || b.hi.y() < a.lo.y();
        CHECK(apart);
      }
  }
}
