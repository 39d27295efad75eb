#include "synth/trajectory.h"

#include <catch2/catch_test_macros.hpp>
#include <cmath>

using namespace dm::synth;

TEST_CASE("robot trajectory: stations under 1 m apart, three tilts, standoff in range", "[synth][trajectory]") {
  const Scene sc = makeScene("abutment");
  std::mt19937_64 rng(3);
  TrajectoryOptions o;
  const auto poses = makeTrajectory(sc, o, rng);
  REQUIRE(poses.size() == 60);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector3d c = poses[i].center();
    const double standoff = c.z() - sc.faceZ(c.x());
    INFO("frame " << i << " centre " << c.transpose());
    CHECK(standoff >= 500);
    CHECK(standoff <= 700);
    const Eigen::Vector3d forward = poses[i].R.row(2).transpose();  // camera z in the world
    const double pitch = std::asin(forward.y()) * 180 / M_PI;
    const double expected = (i % 3 == 0) ? o.tiltDeg : (i % 3 == 1 ? 0.0 : -o.tiltDeg);
    CHECK(std::abs(pitch - expected) < 4);
    if (i >= 3 && i % 3 == 0) CHECK((c - poses[i - 3].center()).norm() < 1000);
  }
}

TEST_CASE("handheld and diaphragm trajectories look at their surfaces", "[synth][trajectory]") {
  for (const char* preset : {"abutment", "diaphragm", "ci"})
    for (const char* kind : {"robot", "handheld"}) {
      const Scene sc = makeScene(preset);
      std::mt19937_64 rng(5);
      TrajectoryOptions o;
      o.kind = kind;
      const auto poses = makeTrajectory(sc, o, rng);
      REQUIRE(static_cast<int>(poses.size()) == defaultFrames(preset, kind));
      // A frame sees its surfaces when most of a 3x3 fan of rays over the central view hits one within
      // 0.3-2.5 m (a frame facing the diaphragm's duct opening still sees the wall around it).
      int seeing = 0;
      for (const auto& p : poses) {
        int hits = 0;
        for (int i = -1; i <= 1; ++i)
          for (int j = -1; j <= 1; ++j) {
            const Eigen::Vector3d ray = p.R.transpose() * Eigen::Vector3d(0.45 * i, 0.3 * j, 1).normalized();
            const auto hit = sc.intersect(p.center(), ray);
            hits += hit && hit->distance > 300 && hit->distance < 2500;
          }
        // ...or looks into an opening of a surface (the diaphragm's duct), which a real pass records too.
        bool intoOpening = false;
        const Eigen::Vector3d f = p.R.row(2).transpose();
        for (const Surface& surf : sc.surfaces) {
          const double denom = f.dot(surf.normal());
          if (surf.openings.empty() || denom >= 0) continue;
          const double d = (surf.origin - p.center()).dot(surf.normal()) / denom;
          const Eigen::Vector3d rel = p.center() + d * f - surf.origin;
          for (const Opening& o : surf.openings)
            intoOpening |=
                rel.dot(surf.u) > o.s0 && rel.dot(surf.u) < o.s1 && rel.dot(surf.v) > o.t0 && rel.dot(surf.v) < o.t1;
        }
        seeing += hits >= 6 || intoOpening;
      }
      INFO(preset << " " << kind);
      CHECK(seeing == static_cast<int>(poses.size()));
    }
  std::mt19937_64 rng(1);
  TrajectoryOptions bad;
  bad.kind = "drone";
  CHECK_THROWS_AS(makeTrajectory(makeScene("ci"), bad, rng), std::invalid_argument);
}
