// Area classes by region: a defect the detector calls spalling in some views and rebar exposure in others is one
// region of the class with most votes, its undecided points recovered; a region no class wins on its own stays
// out; crack points keep their own class.
#include "vote/region_classes.h"

#include <catch2/catch_test_macros.hpp>

#include "core/classes.h"

using namespace dm;

namespace {

vote::PointVotes votesOf(std::uint32_t views, std::initializer_list<std::pair<int, std::uint32_t>> perClass) {
  vote::PointVotes v;
  v.observations = views;
  for (auto [c, n] : perClass) v.perClass[c] += n, v.anyDefect += n;
  v.anyDefect = std::min(v.anyDefect, views);
  return v;
}

}  // namespace

TEST_CASE("area classes are decided by the region's votes", "[vote][region_classes]") {
  const int spalling = *classIndex("spalling"), rebar = *classIndex("rebar_exposure"), crack = *classIndex("crack");
  std::vector<Eigen::Vector3f> pts;
  std::vector<vote::PointVotes> votes;
  // Region A (x 0..48 mm): mostly spalling 3 of 5 views, a stripe rebar 3 of 5, a stripe undecided 2 + 2 of 5.
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 20; ++x) {
      pts.emplace_back(2.5f * x, 2.5f * y, 0.f);
      if (x < 12) votes.push_back(votesOf(5, {{spalling, 3}, {rebar, 1}}));
      else if (x < 16) votes.push_back(votesOf(5, {{rebar, 3}, {spalling, 1}}));
      else votes.push_back(votesOf(5, {{rebar, 2}, {spalling, 2}}));
    }
  // Region B (far away): undecided only, the detector's scattered false positives.
  for (int x = 0; x < 10; ++x) pts.emplace_back(500.f + 2.5f * x, 0.f, 0.f), votes.push_back(votesOf(5, {{rebar, 2}, {spalling, 2}}));
  // A crack through region A keeps its class.
  for (int x = 0; x < 10; ++x) pts.emplace_back(2.5f * x, 12.5f, 0.f), votes.push_back(votesOf(5, {{crack, 4}}));
  vote::Labels l = vote::twoStage(votes, 0.5, 0.5, 3);
  int before[3] = {};
  for (int i = 0; i < 200; ++i) before[l.cls[i] == spalling ? 0 : l.cls[i] == rebar ? 1 : 2]++;
  REQUIRE(before[0] == 120);
  REQUIRE(before[1] == 40);
  REQUIRE(before[2] == 40);  // undecided: no class reaches tau2
  const auto st = vote::regionClasses(pts, votes, l, 7.5, 0.5, 0.5, 3);
  CHECK(st.regions == 2);
  CHECK(st.relabelled == 40);
  CHECK(st.recovered == 40);
  for (int i = 0; i < 200; ++i) CHECK(l.cls[i] == spalling);
  CHECK(l.vc[12] == 0.2f);  // a rebar-stripe point: its own ratio for the region's class
  for (int i = 200; i < 210; ++i) CHECK(l.cls[i] == -1);
  for (int i = 210; i < 220; ++i) CHECK(l.cls[i] == crack);
}
