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

TEST_CASE("a region the views split among three classes takes the one that clearly leads", "[vote][region_classes]") {
  const int separation = *classIndex("material_separation"), spalling = *classIndex("spalling"),
            damage = *classIndex("damage"), leak = *classIndex("leak"), efflorescence = *classIndex("efflorescence");
  std::vector<Eigen::Vector3f> pts;
  std::vector<vote::PointVotes> votes;
  // Region A: 7 of 9 views detect it, 3 as material separation, 2 as spalling, 2 as damage: no class reaches
  // tau2 anywhere. A quarter of it (its edge) is seen by fewer views, with the classes as evenly split.
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 16; ++x) {
      pts.emplace_back(2.5f * x, 2.5f * y, 0.f);
      if (y < 6) votes.push_back(votesOf(9, {{separation, 3}, {spalling, 2}, {damage, 2}}));
      else votes.push_back(votesOf(4, {{separation, 1}, {spalling, 1}, {damage, 1}}));
    }
  // Region B (far away): 6 of 8 views, 3 leak and 3 efflorescence at every point: a tie, left undecided.
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 10; ++x)
      pts.emplace_back(500.f + 2.5f * x, 2.5f * y, 0.f), votes.push_back(votesOf(8, {{leak, 3}, {efflorescence, 3}}));
  // Region C (far away): 7 of 9 views, leak leading at half its points (3 to 2 to 2) and tied with
  // efflorescence at the rest (3 to 3 to 1): over the region leak leads 30 to 25, by under a quarter.
  for (int x = 0; x < 10; ++x) {
    pts.emplace_back(2.5f * x, 500.f, 0.f);
    votes.push_back(x < 5 ? votesOf(9, {{leak, 3}, {efflorescence, 2}, {damage, 2}})
                          : votesOf(9, {{leak, 3}, {efflorescence, 3}, {damage, 1}}));
  }
  // Region D (far away): lifting leads damage 3 to 2 over each pair of points, at half of them alone, but with
  // one and a half views a point: under the two views that agree.
  const int lifting = *classIndex("lifting");
  for (int x = 0; x < 20; ++x) {
    pts.emplace_back(500.f + 2.5f * x, 500.f, 0.f);
    votes.push_back(x % 2 ? votesOf(5, {{lifting, 2}, {damage, 1}}) : votesOf(3, {{lifting, 1}, {damage, 1}}));
  }
  const std::size_t nA = 128, nB = 40;
  for (bool plurality : {false, true}) {
    vote::Labels l = vote::twoStage(votes, 0.5, 0.5, 3);
    for (std::size_t i = 0; i < nA; ++i) REQUIRE(l.cls[i] == -1);
    const auto st = vote::regionClasses(pts, votes, l, 7.5, 0.5, 0.5, 3, plurality);
    CHECK(st.regions == 4);
    CHECK(st.byPlurality == (plurality ? 1 : 0));
    for (std::size_t i = 0; i < nA; ++i) CHECK(l.cls[i] == (plurality ? separation : -1));
    if (plurality) CHECK(l.vc[0] == float(3.0 / 9.0));  // its own ratio for the region's class: below tau2
    for (std::size_t i = nA; i < nA + nB; ++i) CHECK(l.cls[i] == -1);
    for (std::size_t i = nA + nB; i < pts.size(); ++i) CHECK(l.cls[i] == -1);  // regions C and D
  }
}
