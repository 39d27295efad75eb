// Points only two views see, made defect points where both agree on one class and no voted defect point is near
// (vote/few_views.h).
#include "vote/few_views.h"

#include <catch2/catch_test_macros.hpp>
#include <stdexcept>

using namespace dm;
using Eigen::Vector3f;

TEST_CASE("points seen by too few views for the vote are kept where every view agrees, away from voted defects",
          "[vote][few_views]") {
  // Points 10 mm apart along x; eps 5 mm. Point 6 lies 3 mm from point 5, a defect point of the vote.
  std::vector<Vector3f> pts;
  for (int i = 0; i < 6; ++i) pts.emplace_back(10.0f * i, 0, 0);
  pts.emplace_back(53.0f, 0, 0);
  std::vector<vote::PointVotes> v(pts.size());
  v[0] = {2, 2, {0, 0, 0, 2, 0, 0, 0, 0, 0}};  // two views, both rebar exposure: kept
  v[1] = {2, 2, {0, 0, 1, 1, 0, 0, 0, 0, 0}};  // both detected it, as two classes: not
  v[2] = {2, 1, {0, 0, 0, 1, 0, 0, 0, 0, 0}};  // one of two detected it: not
  v[3] = {1, 1, {0, 0, 0, 1, 0, 0, 0, 0, 0}};  // one view: not, whatever it says
  v[4] = {2, 2, {0, 0, 2, 2, 0, 0, 0, 0, 0}};  // both views gave it two classes each: not one class
  v[5] = {6, 6, {6, 0, 0, 0, 0, 0, 0, 0, 0}};  // the vote's crack point
  v[6] = {2, 2, {0, 0, 0, 0, 0, 0, 0, 2, 0}};  // agreed, but 3 mm from a voted defect point: not
  auto l = vote::twoStage(v, 0.5, 0.5, 3);
  REQUIRE(l.cls == std::vector<int>{-1, -1, -1, -1, -1, 0, -1});
  const auto st = vote::fewViewDefects(pts, v, l, 2, 3, 5.0);
  CHECK(st.unanimous == 2);
  CHECK(st.kept == 1);
  CHECK(l.cls == std::vector<int>{3, -1, -1, -1, -1, 0, -1});
  CHECK(l.vd[0] == 1.0f);
  CHECK(l.vc[0] == 1.0f);

  SECTION("nothing when the floor is no higher than the views that must agree") {
    auto l2 = vote::twoStage(v, 0.5, 0.5, 2);
    const auto before = l2.cls;
    CHECK(vote::fewViewDefects(pts, v, l2, 2, 2, 5.0).kept == 0);
    CHECK(l2.cls == before);
  }
  SECTION("one view cannot agree with itself; sizes must match") {
    CHECK_THROWS_AS(vote::fewViewDefects(pts, v, l, 1, 3, 5.0), std::invalid_argument);
    std::vector<Vector3f> fewer(pts.begin(), pts.end() - 1);
    CHECK_THROWS_AS(vote::fewViewDefects(fewer, v, l, 2, 3, 5.0), std::invalid_argument);
  }
}
