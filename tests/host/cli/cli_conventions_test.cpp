// The command line's conventions (README "Command line"): usage errors exit 2 and runtime errors 1; bare
// `defectmap` prints usage; global options before or after the subcommand; every device spec accepted by
// every command and by DEFECTMAP_DEVICE; each subcommand's --help ends with an example; --progress json
// gives one JSON object per line on stdout; -q quiets the terminal, never run.log; run.json has the version.
#include <catch2/catch_test_macros.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <unistd.h>

#include "support/ci_dataset.h"
#include "support/gpu.h"

using namespace dm;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Result {
  int rc;
  std::string out, err;
};

Result call(const std::string& args) {
  // ctest runs each case as its own process, several at once: one stdout file per process.
  const fs::path outFile = fs::path(DEFECTMAP_TEST_CACHE_DIR) / ("cli-conventions-stdout-" + std::to_string(::getpid()) + ".txt");
  fs::create_directories(outFile.parent_path());
  Result r;
  r.rc = test::runDefectmap(args, r.err, outFile.string());
  r.out = slurp(outFile);
  return r;
}

}  // namespace

TEST_CASE("usage: bare defectmap and usage errors exit 2, help exits 0, runtime errors exit 1", "[cli]") {
  const Result bare = call("");
  CHECK(bare.rc == 2);
  CHECK(bare.err.find("Subcommands:") != std::string::npos);
  CHECK(bare.err.find("Exit codes:") != std::string::npos);
  CHECK(call("help").rc == 0);
  CHECK(call("--help").rc == 0);
  CHECK(call("help run").out.find("--out") != std::string::npos);
  CHECK(call("help nosuchcommand").rc == 2);
  CHECK(call("nosuchcommand").rc == 2);
  CHECK(call("run").rc == 2);                                   // SCENE and --out missing
  CHECK(call("run a --out b --no-such-option").rc == 2);        // unknown option
  CHECK(call("run a --out b --detector yolo").rc == 2);         // bad value
  CHECK(call("synth --preset ci --rgb 12 --out x").rc == 2);    // malformed WxH
  CHECK(call("tiles split a --grid 2by2 --out x").rc == 2);
  const Result missing = call("run /nonexistent/dataset.json --out " + (fs::path(DEFECTMAP_TEST_CACHE_DIR) / "cli-none").string());
  CHECK(missing.rc == 1);
  CHECK(missing.err.find("defectmap: error: /nonexistent/dataset.json") != std::string::npos);
  const Result v = call("--version");
  CHECK(v.rc == 0);
  CHECK(v.out.rfind("defectmap 0.", 0) == 0);
}

TEST_CASE("every subcommand's --help ends with an example", "[cli]") {
  for (const char* sub : {"info", "selftest", "synth", "run", "demo", "eval", "tiles", "tiles split", "tiles merge"}) {
    const Result r = call(std::string(sub) + " --help");
    INFO(sub << ": " << r.out);
    CHECK(r.rc == 0);
    const auto at = r.out.rfind("Example:\n  defectmap ");
    REQUIRE(at != std::string::npos);
    CHECK(r.out.find("\n\n", at) == std::string::npos);  // the last block
  }
}

TEST_CASE("every device spec is accepted by every command and by DEFECTMAP_DEVICE", "[cli]") {
  // ref needs no Vulkan; the others need a device (skipped out loud without one, failed under .ci/run).
  for (const char* spec : {"ref", "auto", "lavapipe", "0"}) {
    if (std::string(spec) != "ref") (void)test::gpu();
    INFO("spec " << spec);
    const Result info = call(std::string("info --device ") + spec);
    CHECK(info.rc == 0);
    CHECK(info.out.find("choice: ") != std::string::npos);
    ::setenv("DEFECTMAP_DEVICE", spec, 1);
    const Result env = call("info");
    ::unsetenv("DEFECTMAP_DEVICE");
    CHECK(env.rc == 0);
    // The same device chosen (auto's reason may say "measured now" once and the date after).
    auto chosen = [](const std::string& out) {
      const std::string c = out.substr(std::min(out.find("choice: "), out.size()));
      const auto arrow = c.rfind("-> ");
      return arrow == std::string::npos ? c : c.substr(arrow);
    };
    CHECK(chosen(env.out) == chosen(info.out));
  }
  const Result onLavapipe = call("selftest --device lavapipe");
  CHECK(onLavapipe.rc == 0);
  // The spec from the environment reaches every command; a bad one is named.
  {
    ::setenv("DEFECTMAP_DEVICE", "ref", 1);
    const Result info = call("info"), self = call("selftest");
    ::unsetenv("DEFECTMAP_DEVICE");
    CHECK(info.out.find("choice: reference kernels") != std::string::npos);
    CHECK(self.rc == 0);
    CHECK(self.out.find("reference kernels") != std::string::npos);
  }
  {
    ::setenv("DEFECTMAP_DEVICE", "fastest", 1);
    const Result info = call("info");
    ::unsetenv("DEFECTMAP_DEVICE");
    CHECK(info.rc == 1);
    CHECK(info.err.find("DEFECTMAP_DEVICE 'fastest'") != std::string::npos);
  }
  CHECK(call("selftest --device fastest").rc == 2);
  CHECK(call("info --device 3x").rc == 2);
  const Result self = call("selftest --device ref");
  CHECK(self.rc == 0);
}

TEST_CASE("options after the subcommand; --progress json on stdout; -q keeps run.log; run.json has the version",
          "[cli][run]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  const fs::path out = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "cli-conventions-run";
  fs::remove_all(out);
  // Every global option after the subcommand and its arguments.
  const Result r = call("run " + d.datasetJson.string() + " --out " + out.string() + " --device ref --progress json -q");
  INFO("stderr: " << r.err);
  REQUIRE(r.rc == 0);
  // stdout: JSON lines only; stages start and finish in order, progress counts never exceed their totals,
  // the last line is the result.
  std::istringstream lines(r.out);
  std::string line;
  std::vector<json> events;
  while (std::getline(lines, line)) {
    INFO(line);
    events.push_back(json::parse(line));  // throws on a line that is not JSON
  }
  REQUIRE(events.size() >= 17);
  std::vector<std::string> started, finished;
  for (const auto& e : events) {
    if (e["event"] == "stage") (e["status"] == "start" ? started : finished).push_back(e["stage"]);
    if (e["event"] == "progress") {
      CHECK(e["done"].get<int>() <= e["total"].get<int>());
      CHECK(e["elapsed"].get<double>() >= 0);
      CHECK(e.contains("stage"));
    }
  }
  const std::vector<std::string> order{"dataset", "frames", "reconstruct", "densify", "vote", "cluster", "quantify", "outputs"};
  CHECK(started == order);
  CHECK(finished == order);
  const json& last = events.back();
  CHECK(last["event"] == "result");
  CHECK(last["status"] == "complete");
  CHECK(fs::exists(last["defects_json"].get<std::string>()));
  // The human summary went to stderr, and -q did not empty the log.
  CHECK(r.err.find("report: ") != std::string::npos);
  const std::string log = slurp(out / "run.log");
  CHECK(log.find("[info] device: reference kernels") != std::string::npos);
  CHECK(log.find("[info] vote: ") != std::string::npos);
  const json run = json::parse(std::ifstream(out / "run.json"));
  CHECK(run["version"].get<std::string>().rfind("0.", 0) == 0);
  CHECK(run["version"] != "unknown");
  CHECK(run["options"]["device"] == "ref");

  // -v after the subcommand (the case of the issue) is a global option, not an unexpected argument.
  const Result verbose = call("run " + d.datasetJson.string() + " --out " + out.string() + " --device ref -v");
  CHECK(verbose.rc == 0);
  CHECK(verbose.err.find("[debug]") != std::string::npos);
  // A failure under --progress json ends with a result line saying so.
  const Result bad = call("run /nonexistent --out " + out.string() + " --progress json");
  CHECK(bad.rc == 1);
  CHECK(bad.out.find("\"status\":\"failed\"") != std::string::npos);
}
