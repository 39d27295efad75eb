// SIGINT / SIGTERM during a run: it stops between two steps, run.json says failed and why, no final output is
// left, and what a hard kill leaves behind is cleared by the next run in the folder.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "run/interrupt.h"
#include "run/pipeline.h"
#include "support/ci_dataset.h"

using namespace dm;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path freshOut(const std::string& name) {
  const fs::path out = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "interrupt" / name;
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  return out;
}

json runJson(const fs::path& out) { return json::parse(std::ifstream(out / "run.json")); }

}  // namespace

TEST_CASE("a signal stops the run between two steps: run.json failed, no output left", "[run][interrupt]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  for (const int sig : {SIGINT, SIGTERM}) {
    const fs::path out = freshOut(sig == SIGINT ? "sigint" : "sigterm");
    const fs::path errFile = out.string() + ".err";
    const pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      if (!freopen(errFile.c_str(), "w", stderr) || !freopen("/dev/null", "w", stdout)) _exit(99);
      execl(DEFECTMAP_BIN, DEFECTMAP_BIN, "-q", "run", d.datasetJson.c_str(), "--out", out.c_str(), "--device", "ref",
            static_cast<char*>(nullptr));
      _exit(98);
    }
    // Signal as soon as the first frame product is on disk: densify, vote, cluster, quantify and outputs are ahead.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < deadline &&
           !(fs::exists(out / "stages" / "frames") && !fs::is_empty(out / "stages" / "frames")))
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    kill(pid, sig);
    int status = 0;
    waitpid(pid, &status, 0);
    const std::string err = test::slurp(errFile);
    INFO("stderr: " << err);
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 1);
    CHECK(err.find(sig == SIGINT ? "interrupted by SIGINT" : "interrupted by SIGTERM") != std::string::npos);
    const json r = runJson(out);
    CHECK(r["status"] == "failed");
    CHECK(r["error"].get<std::string>().find("interrupted") != std::string::npos);
    for (const char* f : {"defects.json", "points.ply", "report.html", "inspection_map.png", "defects.ifc"})
      CHECK(!fs::exists(out / f));
  }
}

TEST_CASE("an interrupt in the process fails the run; the next run clears a killed run's temporaries",
          "[run][interrupt]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  const fs::path out = freshOut("in-process");
  run::RunConfig c;
  c.scene = d.datasetJson;
  c.out = out;
  c.device = "ref";
  run::simulateInterrupt(SIGTERM);
  CHECK_THROWS_WITH(run::runPipeline(c), Catch::Matchers::ContainsSubstring("interrupted by SIGTERM"));
  run::simulateInterrupt(0);
  CHECK(runJson(out)["status"] == "failed");
  // What a hard kill in the middle of a write leaves: hidden temporaries of io::writeAtomic.
  std::ofstream(out / ".points.ply.tmp4242-0") << "half";
  fs::create_directories(out / "stages" / "frames");
  std::ofstream(out / "stages" / "frames" / ".000003.bin.tmp4242-7") << "half";
  std::ofstream(out / "notes.tmp1-1") << "not ours: no leading dot";
  run::runPipeline(c);
  CHECK(runJson(out)["status"] == "complete");
  CHECK(!fs::exists(out / ".points.ply.tmp4242-0"));
  CHECK(!fs::exists(out / "stages" / "frames" / ".000003.bin.tmp4242-7"));
  CHECK(fs::exists(out / "notes.tmp1-1"));
  CHECK(fs::exists(out / "defects.json"));
}
