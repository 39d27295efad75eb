#include "geom/camera.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_floating_point.hpp>

#include "synth/sensor.h"

using namespace dm;
using Catch::Matchers::WithinAbs;

TEST_CASE("project(unproject(px)) returns px within 1e-3 px over the whole image", "[geom][camera]") {
  const synth::Sensor s = synth::femtoBoltLike();
  for (const geom::Camera& cam : {s.rgb, s.depth}) {
    double worst = 0;
    for (int v = 0; v < cam.height; v += 7)
      for (int u = 0; u < cam.width; u += 7) {
        const Eigen::Vector2d px(u, v);
        const auto ray = cam.unproject(px);
        REQUIRE(ray);
        const auto back = cam.project(*ray * 800.0);
        REQUIRE(back);
        worst = std::max(worst, (*back - px).norm());
      }
    INFO("camera " << cam.width << "x" << cam.height << " worst round trip " << worst << " px");
    CHECK(worst < 1e-3);
  }
}

TEST_CASE("camera basics: behind the camera, scaling, checks", "[geom][camera]") {
  geom::Camera c = geom::Camera::fromFov(640, 480, 90, 73.74);
  CHECK_THAT(c.fx, WithinAbs(320, 1e-9));
  CHECK_FALSE(c.project(Eigen::Vector3d(0, 0, -1)));
  CHECK_FALSE(c.project(Eigen::Vector3d(1, 1, 0)));
  const auto centre = c.project(Eigen::Vector3d(0, 0, 5));
  REQUIRE(centre);
  CHECK_THAT(centre->x(), WithinAbs(319.5, 1e-12));
  // Half resolution: the same ray lands on the scaled pixel ((x + 0.5) / 2 - 0.5).
  const geom::Camera h = c.scaled(0.5);
  const Eigen::Vector3d p(0.3, -0.2, 2);
  CHECK_THAT(h.project(p)->x(), WithinAbs((c.project(p)->x() + 0.5) * 0.5 - 0.5, 1e-9));
  c.fx = -1;
  CHECK_THROWS_AS(c.check("test camera"), std::invalid_argument);
}
