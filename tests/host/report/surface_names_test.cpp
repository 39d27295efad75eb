// Surface names by orientation and position, from the side the cameras saw.
#include "report/surface_names.h"

#include <catch2/catch_test_macros.hpp>
#include <cmath>

using namespace dm;

namespace {

report::MapPlane plane(Eigen::Vector3d origin, Eigen::Vector3d u, Eigen::Vector3d v, double u0, double u1) {
  report::MapPlane p;
  p.origin = origin;
  p.u = u.normalized();
  p.v = v.normalized();
  p.normal = p.u.cross(p.v);
  p.u0 = u0, p.u1 = u1, p.v0 = 0, p.v1 = 1000;
  return p;
}

}  // namespace

TEST_CASE("surfaces are named by orientation and position", "[report][map]") {
  const Eigen::Vector3d up(0, 0, 1);
  // A wall in the plane y = 2000, from x = 0 to 7 m; the cameras in front of it (y < 2000) see its -y face.
  const auto wall = plane({3500, 2000, 1000}, {1, 0, 0}, {0, 0, 1}, -3500, 3500);
  CHECK(report::surfaceName(wall, up, {3500, 1200, 1000}) == "wall, facing -y, x 0.00 to 7.00 m");
  CHECK(report::surfaceName(wall, up, {3500, 2800, 1000}) == "wall, facing +y, x 0.00 to 7.00 m");
  // Its normal's sign does not matter; without a viewpoint the side is not known.
  auto flipped = wall;
  flipped.normal = -flipped.normal;
  CHECK(report::surfaceName(flipped, up, {3500, 1200, 1000}) == "wall, facing -y, x 0.00 to 7.00 m");
  CHECK(report::surfaceName(wall, up, Eigen::Vector3d::Constant(NAN)) == "wall, facing +/-y, x 0.00 to 7.00 m");
  // A slab at z = 300 mm: a floor from above, a ceiling from below.
  const auto slab = plane({1000, 500, 300}, {1, 0, 0}, {0, 1, 0}, -1000, 1500);
  CHECK(report::surfaceName(slab, up, {1000, 500, 1500}) == "floor, z 0.30 m, x 0.00 to 2.50 m");
  CHECK(report::surfaceName(slab, up, {1000, 500, -800}) == "ceiling, z 0.30 m, x 0.00 to 2.50 m");
  // A side wall running along y, tilted 20 degrees from vertical: still a wall.
  const double t = 20 * M_PI / 180;
  const auto side = plane({0, 1000, 500}, {0, 1, 0}, {std::sin(t), 0, std::cos(t)}, -1000, 1000);
  CHECK(report::surfaceName(side, up, {800, 1000, 500}) == "wall, facing +x, y 0.00 to 2.00 m");
}
