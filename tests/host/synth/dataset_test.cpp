// The written dataset: every preset generates, files are byte-identical for the same seed whatever the
// thread count, the simulated detections parse, and bad requests fail without touching existing folders.
#include <unistd.h>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "support/ci_dataset.h"
#include "synth/synth.h"

using namespace dm::synth;
namespace fs = std::filesystem;
using Catch::Matchers::ContainsSubstring;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("defectmap-test-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(p);
  return p;
}

SynthOptions tiny(const std::string& preset) {
  SynthOptions o;
  o.preset = preset;
  o.seed = 5;
  o.rgbWidth = 160;
  o.rgbHeight = 90;
  o.depthWidth = 48;
  o.depthHeight = 48;
  o.trajectory.frames = 6;
  o.rgbSamples = 4;
  return o;
}

}  // namespace

TEST_CASE("every preset and trajectory generates a complete dataset", "[synth][dataset]") {
  for (const char* preset : {"abutment", "diaphragm", "ci"})
    for (const char* kind : {"robot", "handheld"}) {
      SynthOptions o = tiny(preset);
      o.trajectory.kind = kind;
      const fs::path out = scratch(std::string(preset) + "-" + kind);
      const SynthSummary s = generateDataset(o, out);
      INFO(preset << " " << kind);
      CHECK(s.frames == 6);
      const auto ds = nlohmann::json::parse(dm::test::slurp(out / "dataset.json"));
      const auto gt = nlohmann::json::parse(dm::test::slurp(out / "gt.json"));
      CHECK(ds["frames"].size() == 6);
      CHECK(ds["rgb_camera"]["width"] == 160);
      CHECK(gt["defects"].size() == static_cast<std::size_t>(s.defects));
      for (const auto& f : ds["frames"]) {
        const cv::Mat rgb = cv::imread((out / f["rgb"].get<std::string>()).string(), cv::IMREAD_UNCHANGED);
        const cv::Mat depth = cv::imread((out / f["depth"].get<std::string>()).string(), cv::IMREAD_UNCHANGED);
        CHECK((rgb.cols == 160 && rgb.rows == 90 && rgb.type() == CV_8UC3));
        CHECK((depth.cols == 48 && depth.type() == CV_16U));
        CHECK(fs::exists(out / f["masks"].get<std::string>()));
      }
      std::istringstream images(dm::test::slurp(out / "gt_sparse" / "images.txt"));
      int poseLines = 0;
      for (std::string line; std::getline(images, line);) poseLines += !line.empty() && line[0] != '#';
      CHECK(poseLines == 6);
      fs::remove_all(out);
    }
}

TEST_CASE("the same seed gives byte-identical files with one thread or several", "[synth][dataset]") {
  SynthOptions o = tiny("ci");
  o.rgbWidth = 192;
  o.rgbHeight = 108;
  o.threads = 1;
  const fs::path a = scratch("det-a"), b = scratch("det-b");
  generateDataset(o, a);
  o.threads = 3;
  generateDataset(o, b);
  int files = 0;
  for (const auto& e : fs::recursive_directory_iterator(a)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), a);
    INFO(rel.string());
    REQUIRE(fs::exists(b / rel));
    CHECK(dm::test::slurp(e.path()) == dm::test::slurp(b / rel));
    ++files;
  }
  CHECK(files > 30);
  o.seed = 6;
  const fs::path c = scratch("det-c");
  generateDataset(o, c);
  CHECK(dm::test::slurp(a / "rgb" / "000002.png") != dm::test::slurp(c / "rgb" / "000002.png"));
  for (const auto& p : {a, b, c}) fs::remove_all(p);
}

TEST_CASE("simulated detections are well-formed YOLO-seg lines", "[synth][dataset]") {
  SynthOptions o = tiny("ci");
  o.rgbWidth = 384;
  o.rgbHeight = 216;
  o.trajectory.frames = 0;  // the preset's 18
  const fs::path out = scratch("yolo");
  generateDataset(o, out);
  int lines = 0;
  for (const auto& e : fs::directory_iterator(out / "masks")) {
    if (e.path().extension() != ".txt") continue;
    std::istringstream in(dm::test::slurp(e.path()));
    for (std::string line; std::getline(in, line);) {
      std::istringstream fields(line);
      std::vector<double> v;
      for (double x; fields >> x;) v.push_back(x);
      INFO(e.path().filename().string() << ": " << line.substr(0, 60));
      REQUIRE(v.size() >= 1 + 6 + 1);
      CHECK(v.size() % 2 == 0);  // class, pairs, confidence
      CHECK((v[0] >= 0 && v[0] <= 8 && v[0] == std::floor(v[0])));
      for (std::size_t i = 1; i + 1 < v.size(); ++i) CHECK((v[i] >= 0 && v[i] <= 1));
      CHECK((v.back() > 0 && v.back() < 1));
      ++lines;
    }
  }
  CHECK(lines > 10);
  fs::remove_all(out);
}

TEST_CASE("synth refuses to overwrite what it did not write", "[synth][dataset]") {
  const fs::path out = scratch("guard");
  fs::create_directories(out);
  std::ofstream(out / "precious.txt") << "user data";
  SynthOptions o = tiny("ci");
  CHECK_THROWS_WITH(generateDataset(o, out), ContainsSubstring("exists; pass --force"));
  o.force = true;
  CHECK_THROWS_WITH(generateDataset(o, out), ContainsSubstring("not a defectmap synth folder"));
  CHECK(dm::test::slurp(out / "precious.txt") == "user data");
  o.preset = "bridge";
  CHECK_THROWS_WITH(generateDataset(o, scratch("bad")), ContainsSubstring("unknown preset 'bridge'"));
  fs::remove_all(out);
}

TEST_CASE("detector statistics count clusters the way paper 000 evaluates", "[synth][detector]") {
  // Four GT defects: 0 detected in 3 of 4 views, 1 in 1 of 4, 2 never, 3 never observed. One distractor fired in
  // 1 of 3 views, one in 2 of 2; three random false positives.
  std::vector<DetectionLog> logs(4);
  for (int v = 0; v < 4; ++v) {
    logs[v].observed = {0, 1, 2};
    if (v < 3) logs[v].detected.push_back(0);
    if (v == 0) logs[v].detected.push_back(1);
  }
  for (int v = 0; v < 3; ++v) logs[v].distractorsSeen.push_back(7);
  logs[1].distractorsFired.push_back(7);
  for (int v = 0; v < 2; ++v) {
    logs[v].distractorsSeen.push_back(9);
    logs[v].distractorsFired.push_back(9);
  }
  logs[0].randomFalsePositives = 2;
  logs[3].randomFalsePositives = 1;
  const DetectorStats s = detectorStats(4, logs);
  CHECK(s.detectedAnywhere == 2);
  CHECK(s.distractorClusters == 2);
  CHECK(s.randomFalsePositives == 3);
  CHECK(s.survivingTruth == 1);        // 3/4 >= 0.5; 1/4 is voted out
  CHECK(s.survivingDistractors == 1);  // 2/2 survives, 1/3 does not
  CHECK(s.recallNoVote == 0.5);
  CHECK(s.precisionNoVote == 2.0 / 7.0);
  CHECK(s.recallVote == 0.25);
  CHECK(s.precisionVote == 0.5);
}
