// Bad input to `defectmap run`: one clear line on stderr, a non-zero exit, and no result written.
#include <catch2/catch_test_macros.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "support/ci_dataset.h"

using namespace dm;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Case {
  fs::path dir;
  json dataset;
};

Case copyOf(const test::CiDataset& d, const std::string& name) {
  const fs::path dir = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "bad-input" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const char* sub : {"rgb", "depth", "masks"}) fs::copy(d.root / sub, dir / sub, fs::copy_options::recursive);
  fs::copy(d.root / "gt_sparse", dir / "gt_sparse", fs::copy_options::recursive);
  return {dir, json::parse(std::ifstream(d.datasetJson))};
}

void expectFailure(const Case& c, const std::string& extra, const std::string& expected) {
  std::ofstream(c.dir / "dataset.json") << c.dataset.dump(1);
  const fs::path out = c.dir / "out";
  std::string err;
  const int rc = test::runDefectmap("-q run " + (c.dir / "dataset.json").string() + " --out " + out.string() + " " + extra, err);
  INFO("stderr: " << err);
  CHECK(rc != 0);
  CHECK(err.find("defectmap: error: ") != std::string::npos);
  CHECK(err.find(expected) != std::string::npos);
  CHECK(std::count(err.begin(), err.end(), '\n') <= 1);
  CHECK(!fs::exists(out / "defects.json"));
  CHECK(!fs::exists(out / "report.html"));
}

}  // namespace

TEST_CASE("bad input is one line, a non-zero exit and nothing half-written", "[run][cli]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  {
    auto c = copyOf(d, "missing-depth");
    fs::remove(c.dir / "depth" / "000004.png");
    expectFailure(c, "", "frames[4].depth");
  }
  {
    auto c = copyOf(d, "depth-size");
    cv::imwrite((c.dir / "depth" / "000002.png").string(), cv::Mat::zeros(10, 12, CV_16U));
    expectFailure(c, "", "000002.png: depth is 12x10");
  }
  {
    auto c = copyOf(d, "corrupt-png");
    std::ofstream(c.dir / "rgb" / "000003.png", std::ios::trunc) << "not a png";
    expectFailure(c, "", "000003.png: cannot be read as an image");
  }
  {
    auto c = copyOf(d, "no-masks");
    for (auto& f : c.dataset["frames"]) std::ofstream(c.dir / f["masks"].get<std::string>(), std::ios::trunc);
    expectFailure(c, "", "hold no masks at all");
  }
  {
    auto c = copyOf(d, "unknown-key");
    std::ofstream(c.dir / "config.yaml") << "vote:\n  tau1: 0.5\n  tua2: 0.5\n";
    expectFailure(c, "--config " + (c.dir / "config.yaml").string(), "vote.tua2: unknown key");
  }
  {
    auto c = copyOf(d, "colmap-missing");
    std::ofstream(c.dir / "config.yaml") << "reconstruct:\n  poses: colmap\n  colmap: /nonexistent/colmap\n";
    expectFailure(c, "--config " + (c.dir / "config.yaml").string(), "COLMAP could not be started");
  }
  {
    auto c = copyOf(d, "unwritable");
    std::ofstream(c.dir / "a-file") << "x";
    std::ofstream(c.dir / "dataset.json") << c.dataset.dump(1);
    std::string err;
    const int rc = test::runDefectmap("-q run " + (c.dir / "dataset.json").string() + " --out " + (c.dir / "a-file" / "out").string(), err);
    CHECK(rc != 0);
    CHECK(err.find("defectmap: error: ") != std::string::npos);
  }
  {
    auto c = copyOf(d, "foreign-folder");
    fs::create_directories(c.dir / "out");
    std::ofstream(c.dir / "out" / "thesis.docx") << "precious";
    std::ofstream(c.dir / "dataset.json") << c.dataset.dump(1);
    std::string err;
    const int rc = test::runDefectmap("-q run " + (c.dir / "dataset.json").string() + " --out " + (c.dir / "out").string(), err);
    CHECK(rc != 0);
    CHECK(err.find("is not a defectmap run folder") != std::string::npos);
    CHECK(fs::exists(c.dir / "out" / "thesis.docx"));
    CHECK(!fs::exists(c.dir / "out" / "run.log"));
  }
}
