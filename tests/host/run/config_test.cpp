// The config file: every number range-checked as the type it is (never wrapped or truncated), every string
// choice checked, unknown keys refused; each with the file and the option named.
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <nlohmann/json.hpp>

#include "io/format_error.h"
#include "run/config.h"

using namespace dm;
using Catch::Matchers::ContainsSubstring;
using nlohmann::json;

namespace {

void refuses(const json& j, const std::string& expected) {
  run::RunConfig c;
  INFO(j.dump());
  CHECK_THROWS_WITH(run::applyConfigJson(j, "my.yaml", c), ContainsSubstring("my.yaml: ") && ContainsSubstring(expected));
}

}  // namespace

TEST_CASE("config: numbers are range-checked integers or numbers, never wrapped", "[run][config]") {
  refuses({{"vote", {{"min_views", -1}}}}, "vote.min_views: must be an integer from 1");
  refuses({{"vote", {{"min_views", 2.7}}}}, "vote.min_views: must be an integer");
  refuses({{"cluster", {{"min_pts", 99999999999ll}}}}, "cluster.min_pts: must be an integer from 1 to 1000000 (got 99999999999)");
  refuses({{"vote", {{"tau1", 2}}}}, "vote.tau1: must be a number > 0 and <= 1 (got 2)");
  refuses({{"vote", {{"tau2", 0}}}}, "vote.tau2");
  refuses({{"vote", {{"frame_batch", 0}}}}, "vote.frame_batch");
  refuses({{"reconstruct", {{"voxel_mm", "fine"}}}}, "reconstruct.voxel_mm: must be a number");
  refuses({{"reconstruct", {{"matcher", "fast"}}}}, "reconstruct.matcher: must be one of sequential, exhaustive");
  refuses({{"outputs", {{"ifc", 1}}}}, "outputs.ifc: must be true or false");
  refuses({{"vote", {{"tua2", 0.5}}}}, "vote.tua2: unknown key");
  refuses({{"voting", json::object()}}, "voting: unknown section");
  refuses({{"quantify", {{"standards", "EN"}}}}, "quantify.standards: must be a list of strings");
  run::RunConfig c;
  run::applyConfigJson({{"vote", {{"min_views", 4}, {"tau1", 0.6}}}, {"cluster", {{"eps_mm", 7.5}}}}, "ok.yaml", c);
  CHECK(c.vote.minViews == 4u);
  CHECK(c.vote.tau1 == 0.6);
  CHECK(c.cluster.eps == 7.5);
  CHECK(c.toJson()["vote"]["min_views"] == 4);
  // Options set in code get the same checks at the start of a run.
  c.frameBatch = 0;
  CHECK_THROWS_WITH(c.check(), ContainsSubstring("vote.frame_batch"));
}

TEST_CASE("config: two views at least must agree for a point too few views see", "[run][config]") {
  run::RunConfig c;
  c.vote.unanimousViews = 1;
  CHECK_THROWS_WITH(c.check(), ContainsSubstring("vote.unanimous_views must be 0 (never) or >= 2"));
  c.vote.unanimousViews = 0;
  CHECK_NOTHROW(c.check());
}
