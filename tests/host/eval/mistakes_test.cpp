// eval's account of what went wrong: each false positive and each miss named by kind.
#include "eval/detection_eval.h"

#include <catch2/catch_test_macros.hpp>

using namespace dm;

namespace {
std::vector<std::uint32_t> join(std::vector<std::uint32_t> a, const std::vector<std::uint32_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

TEST_CASE("eval names every false positive and every miss by kind", "[eval][mistakes]") {
  // GT: 0 crack, 1 spalling, 2 leak, 3 damage. Points are numbered so that their GT is known: 1000*g + k lies on
  // GT g (g = 0..3), 9000+ on none.
  const std::vector<int> gtClass = {0, 2, 6, 5};
  auto onto = [](int g, int n, int from = 0) {
    std::vector<std::uint32_t> p;
    for (int k = 0; k < n; ++k) p.push_back(static_cast<std::uint32_t>(g < 0 ? 9000 + from + k : 1000 * g + from + k));
    return p;
  };
  const std::vector<eval::PredictedInstance> pred = {
      {0, onto(0, 200)},                          // 0: the crack: matched
      {0, onto(0, 10, 300)},                      // 1: a second piece of it: fragment
      {2, onto(3, 80)},                           // 2: spalling on the damage: class swap
      {2, onto(-1, 5)},                           // 3: speck
      {6, onto(-1, 100, 100)},                    // 4: leak on nothing: false detection
      {6, join(onto(2, 10), onto(-1, 90, 300))},  // 5: leak, a tenth on the leak: beside
  };
  const auto near = [](std::uint32_t p) { return p >= 9000 ? std::vector<int>{} : std::vector<int>{static_cast<int>(p / 1000)}; };
  const auto score = eval::scoreDetections(pred, gtClass, near);
  REQUIRE(score.truePositives == 1);
  REQUIRE(score.matchOf[0] == 0);
  const auto m = eval::explainMistakes(pred, gtClass, score, eval::overlaps(pred, near));
  REQUIRE(m.falsePositives.size() == 5);
  const std::vector<std::string> fpKinds = {"fragment", "class swap", "speck", "false detection", "beside"};
  for (std::size_t k = 0; k < fpKinds.size(); ++k) {
    INFO("instance " << m.falsePositives[k].instance);
    CHECK(m.falsePositives[k].instance == static_cast<int>(k + 1));
    CHECK(m.falsePositives[k].kind == fpKinds[k]);
  }
  CHECK(m.falsePositives[0].gt == 0);
  CHECK(m.falsePositives[1].gt == 3);
  CHECK(m.falsePositives[4].gt == 2);
  REQUIRE(m.misses.size() == 3);
  CHECK(m.misses[0].gt == 1);
  CHECK(m.misses[0].kind == "not detected");
  CHECK(m.misses[1].gt == 2);
  CHECK(m.misses[1].kind == "in pieces or beside");
  CHECK(m.misses[1].instance == 5);
  CHECK(m.misses[2].gt == 3);
  CHECK(m.misses[2].kind == "detected as another class");
  CHECK(m.misses[2].instance == 2);
}

TEST_CASE("a false positive on a stain, joint or tie hole the scene lists is a distractor", "[eval][mistakes]") {
  // Points 9000-9099 lie on distractor 4, 9100+ on none; 1000+ on GT 0 (a crack).
  const std::vector<int> gtClass = {0};
  auto run = [](std::uint32_t from, int n) {
    std::vector<std::uint32_t> p;
    for (int k = 0; k < n; ++k) p.push_back(from + static_cast<std::uint32_t>(k));
    return p;
  };
  const std::vector<eval::PredictedInstance> pred = {
      {0, run(1000, 200)},                         // 0: the crack: matched
      {6, run(9000, 60)},                          // 1: a leak on the stain: distractor
      {6, join(run(9000, 20), run(9100, 80))},     // 2: a fifth on it: false detection still
      {0, join(run(1200, 10), run(9020, 50))},     // 3: a crack beside the crack, mostly on the joint: distractor
      {2, run(9050, 12)},                          // 4: a speck on it: distractor
      {0, run(1300, 80)},                          // 5: a second piece of the crack: fragment, not a distractor
  };
  const auto near = [](std::uint32_t p) { return p >= 9000 ? std::vector<int>{} : std::vector<int>{0}; };
  const auto score = eval::scoreDetections(pred, gtClass, near);
  auto m = eval::explainMistakes(pred, gtClass, score, eval::overlaps(pred, near));
  eval::nameDistractors(m, pred, [](std::uint32_t p) { return p >= 9000 && p < 9100 ? 4 : -1; });
  REQUIRE(m.falsePositives.size() == 5);
  const std::vector<std::string> kinds = {"distractor", "false detection", "distractor", "distractor", "fragment"};
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    INFO("instance " << m.falsePositives[k].instance);
    CHECK(m.falsePositives[k].kind == kinds[k]);
    CHECK(m.falsePositives[k].distractor == (kinds[k] == "distractor" ? 4 : -1));
  }
  CHECK(m.falsePositives[2].gt == -1);  // it was beside GT 0; the distractor explains it
  CHECK(m.falsePositives[4].gt == 0);
}
