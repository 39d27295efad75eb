// Pieces of one area defect joined by the views that hold them in one mask region (quantify/area_pieces.h): which
// component of a drawn mask each instance's projected points lie in, and the rule that joins two instances (held
// together by two views, apart by none).
#include "quantify/area_pieces.h"

#include <catch2/catch_test_macros.hpp>
#include <opencv2/imgproc.hpp>

#include "quantify/views.h"

using namespace dm;

namespace {

constexpr int kLifting = 7;

// A 200 x 100 pinhole camera at the origin looking along +z; a point per pixel of `box` on the plane z = 1000 mm.
geom::Camera camera() {
  geom::Camera c;
  c.width = 200;
  c.height = 100;
  c.fx = c.fy = 100;
  c.cx = 99.5;
  c.cy = 49.5;
  return c;
}
quantify::InstancePoints piece(cv::Rect box) {
  quantify::InstancePoints p;
  p.cls = kLifting;
  for (int v = box.y; v < box.y + box.height; ++v)
    for (int u = box.x; u < box.x + box.width; ++u)
      p.points.emplace_back(static_cast<float>((u - 99.5) * 10), static_cast<float>((v - 49.5) * 10), 1000.f);
  return p;
}
cv::Mat maskOf(const std::vector<cv::Rect>& rects, int cls = kLifting) {
  cv::Mat m = cv::Mat::zeros(100, 200, CV_16U);
  for (const auto& r : rects) m(r).setTo(1 << cls);
  return m;
}

}  // namespace

TEST_CASE("an instance's main component is the mask region most of its points lie in", "[quantify][area_pieces]") {
  const auto cam = camera();
  const geom::Pose pose;
  const auto a = piece({20, 30, 20, 30}), b = piece({60, 30, 20, 30});
  const std::vector<const quantify::InstancePoints*> both{&a, &b};
  auto mains = [&](const cv::Mat& mask) {
    return quantify::mainComponents(both, cam, pose, mask, quantify::classComponents(mask, kLifting), 0.5);
  };
  // One region over both: the same component, not 0.
  const auto one = mains(maskOf({{15, 25, 70, 40}}));
  CHECK(one[0] != 0);
  CHECK(one[0] == one[1]);
  // Two regions with a gap between the pieces.
  const auto two = mains(maskOf({{15, 25, 30, 40}, {55, 25, 30, 40}}));
  CHECK(two[0] != 0);
  CHECK(two[1] != 0);
  CHECK(two[0] != two[1]);
  // b's points 40 % on the mask: the view did not detect it whole enough to say.
  const auto part = mains(maskOf({{15, 25, 30, 40}, {60, 25, 8, 40}}));
  CHECK(part[0] != 0);
  CHECK(part[1] == 0);
  // b's points over two regions, 60 % in one: that one.
  const auto split = mains(maskOf({{15, 25, 30, 40}, {60, 25, 12, 40}, {73, 25, 10, 40}}));
  CHECK(split[1] != 0);
  CHECK(split[1] != split[0]);
  // Another class's mask is no region of this one.
  const auto other = mains(maskOf({{15, 25, 70, 40}}, 3));
  CHECK(other[0] == 0);
  CHECK(other[1] == 0);
}

TEST_CASE("two area instances join when two views hold them in one region and none in two", "[quantify][area_pieces]") {
  SECTION("held together by two views: joined, with a third transitively") {
    quantify::AreaPieces p(4);
    p.addView({0, 1}, {5, 5});
    p.addView({0, 1, 2}, {3, 3, 3});
    p.addView({1, 2}, {2, 2});
    const auto g = p.groups();
    REQUIRE(g.size() == 2);
    CHECK(g[0] == std::vector<int>{0, 1, 2});
    CHECK(g[1] == std::vector<int>{3});
  }
  SECTION("one view is not enough") {
    quantify::AreaPieces p(2);
    p.addView({0, 1}, {5, 5});
    CHECK(p.groups().empty());
    CHECK(p.groups(1).size() == 1);
  }
  SECTION("a view that parts them keeps them apart") {
    quantify::AreaPieces p(2);
    p.addView({0, 1}, {5, 5});
    p.addView({0, 1}, {4, 4});
    p.addView({0, 1}, {1, 2});
    CHECK(p.groups().empty());
    CHECK(p.pairs().at({0, 1}).together == 2);
    CHECK(p.pairs().at({0, 1}).apart == 1);
  }
  SECTION("a view that did not detect one of them says nothing") {
    quantify::AreaPieces p(2);
    p.addView({0, 1}, {5, 5});
    p.addView({1, 0}, {0, 7});
    p.addView({1, 0}, {4, 4});
    const auto g = p.groups();
    REQUIRE(g.size() == 1);
    CHECK(g[0] == std::vector<int>{0, 1});
    CHECK(p.pairs().at({0, 1}).apart == 0);
  }
  SECTION("mismatched lists are refused") {
    quantify::AreaPieces p(2);
    CHECK_THROWS_AS(p.addView({0, 1}, {5}), std::invalid_argument);
  }
}
