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

TEST_CASE("camera: an implausible calibration is told from real lenses", "[camera]") {
  auto cam = geom::Camera::fromFov(1280, 720, 80, 51);
  CHECK(cam.implausibility().empty());
  cam.dist = {-0.28, 0.09, 0.001, -0.0005, -0.015, 0, 0, 0};  // a typical wide-angle barrel lens
  CHECK(cam.implausibility().empty());
  const auto wide = synth::femtoBoltLike().depth;  // a ToF depth camera's 120 x 120 degree field
  INFO(wide.implausibility());
  CHECK(wide.implausibility().empty());
  cam.dist = {1e6, 0, 0, 0, 0, 0, 0, 0};  // the whole image within a degree of the axis
  INFO(cam.implausibility());
  CHECK(cam.implausibility().find("the distortion does not invert at pixel (-0.5, -0.5)") != std::string::npos);
  cam.dist = {40, 0, 0, 0, 0, 0, 0, 0};  // inverts, but squeezes the image towards the axis
  INFO(cam.implausibility());
  CHECK(cam.implausibility().find("as far off axis as a pinhole would") != std::string::npos);
  cam.dist = {-2.0, 0, 0, 0, 0, 0, 0, 0};  // folds back inside the image
  CHECK(!cam.implausibility().empty());
}
