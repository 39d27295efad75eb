// The bodies of defects.ifc against shapes with known areas: an area defect's outline on its plane, a crack's
// ribbon of its width along its bent polyline, the host's surface rectangles; and the STEP text that carries them.
#include "report/ifc_geometry.h"

#include <Eigen/Geometry>
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <random>

#include "cluster/instances.h"
#include "report/ifc.h"

using namespace dm;
using Catch::Approx;

namespace {

quantify::DefectRecord recordOf(const std::vector<Eigen::Vector3f>& pts, int cls) {
  quantify::DefectRecord d;
  d.cls = cls;
  std::vector<std::uint32_t> all(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  Eigen::Vector3d ev;
  cluster::principalAxes(pts, all, d.centroid, d.axes, ev);
  return d;
}

}  // namespace

TEST_CASE("an area defect's body is its outline on its plane, concave where it is", "[report][ifc]") {
  // An L: a 120 x 80 mm patch without its 60 x 40 mm upper right quarter (6000 mm², its convex hull 8400 mm²),
  // on a wall tilted about two axes, sampled as the densified cloud is: one point per 2.5 mm voxel, jittered,
  // with 0.3 mm of depth noise.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> j(-1.1, 1.1);
  std::normal_distribution<double> noise(0, 0.3);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitY())).toRotationMatrix();
  std::vector<Eigen::Vector3f> pts;
  for (double y = 1.25; y < 80; y += 2.5)
    for (double x = 1.25; x < 120; x += 2.5) {
      if (x > 60 && y > 40) continue;
      pts.push_back((R * Eigen::Vector3d(x + j(rng), y + j(rng), noise(rng)) + Eigen::Vector3d(500, 900, 40)).cast<float>());
    }
  const auto d = recordOf(pts, 2);
  const report::FaceSet f = report::areaBody(pts, d, 2.5);
  REQUIRE(f.triangles.size() >= 2);
  // The L, not its hull (8400), to the body's resolution: within a 5 mm cell all round its 400 mm outline (the
  // jittered points stand out of it by up to 1.1 mm). The area itself is measured on the points' density
  // (plane_raster.h), not on the body.
  CHECK(f.area() > 0.97 * 6000);
  CHECK(f.area() < 6000 + 5 * 400);
  const Eigen::Vector3d n = R.col(2);
  for (const auto& v : f.vertices) CHECK(std::abs((v - d.centroid).dot(n)) < 1.0);  // on the plane
  // The notch is open: no triangle's centre lies in it.
  for (const auto& t : f.triangles) {
    const Eigen::Vector3d c = (f.vertices[t[0]] + f.vertices[t[1]] + f.vertices[t[2]]) / 3;
    const Eigen::Vector3d local = R.transpose() * (c - Eigen::Vector3d(500, 900, 40));
    CHECK_FALSE((local.x() > 64 && local.y() > 44));
  }
}

TEST_CASE("a crack's body is a ribbon of its width along its bent polyline", "[report][ifc]") {
  // An L-shaped crack: 200 mm along x, then 100 mm along y, on the plane z = 0.
  std::vector<Eigen::Vector3f> pts;
  for (double t = 0; t <= 200; t += 0.5) pts.emplace_back(static_cast<float>(t), 0.f, 0.f);
  for (double t = 0.5; t <= 100; t += 0.5) pts.emplace_back(200.f, static_cast<float>(t), 0.f);
  auto d = recordOf(pts, 0);
  d.axes.col(2) = Eigen::Vector3d::UnitZ() * (d.axes.col(2).z() < 0 ? -1 : 1);
  const double width = 1.2;
  const report::FaceSet f = report::crackBody(pts, d, width, 10);
  REQUIRE(f.triangles.size() >= 2);
  // Area = width x polyline length; the polyline of binned means cuts the corner a little, so it lies between
  // the chord of the two legs' ends and the legs' sum (300 mm).
  const double length = f.area() / width;
  CHECK(length > std::hypot(200.0, 100.0));
  CHECK(length < 300.0);
  CHECK(length == Approx(300.0).epsilon(0.1));
  for (const auto& v : f.vertices) CHECK(std::abs(v.z()) < 1e-6);
  CHECK(report::crackBody(pts, d, 0.0).triangles.empty());  // nothing to draw without a width
}

TEST_CASE("the host's body is its surfaces; the IFC text carries every body", "[report][ifc]") {
  report::PlaneSegmentation seg;
  report::MapPlane p;
  p.origin = {0, 0, 0};
  p.u = {1, 0, 0};
  p.v = {0, 1, 0};
  p.normal = {0, 0, 1};
  p.u0 = -100, p.u1 = 7000, p.v0 = 0, p.v1 = 2500;
  seg.planes = {p, p};
  seg.planes[1].origin = {0, 0, 300};
  const report::FaceSet host = report::hostBody(seg);
  CHECK(host.triangles.size() == 4);
  CHECK(host.area() == Approx(2 * 7100.0 * 2500.0));
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 50; ++i) pts.emplace_back(100.f + i, 200.f + (i % 7), 0.f);
  auto d = recordOf(pts, 2);
  d.id = 4;
  report::IfcBodies bodies{{report::areaBody(pts, d, 2.5)}, host};
  const std::string text = report::ifcText({d}, bodies, "wall", "2026-12-17T00:00:00");
  CHECK(text.find("IFCTRIANGULATEDFACESET(") != std::string::npos);
  CHECK(text.find("IFCSHAPEREPRESENTATION(") != std::string::npos);
  std::size_t sets = 0;
  for (std::size_t at = 0; (at = text.find("IFCTRIANGULATEDFACESET(", at)) != std::string::npos; ++at) ++sets;
  CHECK(sets == 2);  // the defect's and the host's
  CHECK(text.find("'DefectMap_Defect'") != std::string::npos);
  CHECK(text.find("Pset_") == std::string::npos);
  CHECK(text.find("IFCSIUNIT(*,.AREAUNIT.,.MILLI.,.SQUARE_METRE.)") != std::string::npos);
}
