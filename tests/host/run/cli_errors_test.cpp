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

namespace {

json runJson(const fs::path& out) { return json::parse(std::ifstream(out / "run.json")); }

int runInto(const Case& c, const fs::path& out, std::string& err) {
  std::ofstream(c.dir / "dataset.json") << c.dataset.dump(1);
  return test::runDefectmap("-q run " + (c.dir / "dataset.json").string() + " --out " + out.string(), err);
}

}  // namespace

TEST_CASE("no detection in any frame is a result: zero defects, every output written", "[run][cli]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  auto c = copyOf(d, "no-detections");
  for (auto& f : c.dataset["frames"]) std::ofstream(c.dir / f["masks"].get<std::string>(), std::ios::trunc);
  const fs::path out = c.dir / "out";
  std::string err;
  REQUIRE(runInto(c, out, err) == 0);
  const json defects = json::parse(std::ifstream(out / "defects.json"));
  CHECK(defects["defects"].empty());
  CHECK(defects["summary"]["defects"] == 0);
  for (const char* f : {"points.ply", "inspection_map.png", "inspection_map.svg", "report.html", "defects.ifc"})
    CHECK(fs::file_size(out / f) > 0);
  CHECK(runJson(out)["status"] == "complete");
  CHECK(err.find("no detections at all") != std::string::npos);  // said, as a warning
}

TEST_CASE("a run folder is known by its run.json; a failed re-run leaves no earlier result looking current",
          "[run][cli]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  auto c = copyOf(d, "rerun");
  const fs::path out = c.dir / "out";
  std::string err;
  REQUIRE(runInto(c, out, err) == 0);
  CHECK(runJson(out)["status"] == "complete");
  REQUIRE(fs::exists(out / "defects.json"));

  // eval knows the points.ply its defects.json was written with: by hash, and by count for older files.
  const fs::path other = c.dir / "other-cloud";
  fs::create_directories(other);
  std::string ply = test::slurp(out / "points.ply");
  ply[ply.size() - 5] ^= 0x5a;
  std::ofstream(other / "points.ply", std::ios::binary) << ply;
  fs::copy_file(out / "defects.json", other / "defects.json", fs::copy_options::overwrite_existing);
  const std::string eval = "eval --gt " + d.gtJson.string() + " --pred " + (other / "defects.json").string();
  CHECK(test::runDefectmap(eval, err) != 0);
  CHECK(err.find("not the points.ply that") != std::string::npos);
  json old = json::parse(std::ifstream(out / "defects.json"));
  old.erase("points_file");
  old["points"] = old["points"].get<int>() + 7;
  std::ofstream(other / "defects.json") << old.dump();
  CHECK(test::runDefectmap(eval, err) != 0);
  CHECK(err.find("points, ") != std::string::npos);
  CHECK(err.find("(from another run?)") != std::string::npos);
  CHECK(test::runDefectmap("eval --gt " + d.gtJson.string() + " --pred " + (out / "defects.json").string(), err) == 0);

  // The same folder again with a truncated depth image: exit 1, the earlier outputs gone, run.json says why.
  const std::string png = test::slurp(c.dir / "depth" / "000005.png");
  std::ofstream(c.dir / "depth" / "000005.png", std::ios::binary | std::ios::trunc) << png.substr(0, png.size() / 3);
  CHECK(runInto(c, out, err) != 0);
  for (const char* f : {"defects.json", "points.ply", "inspection_map.png", "report.html", "defects.ifc", "sparse"})
    CHECK(!fs::exists(out / f));
  const json failed = runJson(out);
  CHECK(failed["status"] == "failed");
  CHECK(failed["error"].get<std::string>().find("000005.png") != std::string::npos);
  CHECK(fs::exists(out / "run.log"));

  // Only its own run.json makes a folder a run folder: a user's run.log or stages/ folder does not.
  for (const char* name : {"run.log", "stages"}) {
    const fs::path foreign = c.dir / (std::string("foreign-") + name);
    fs::create_directories(foreign);
    if (std::string(name) == "run.log") std::ofstream(foreign / name) << "my notes\n";
    else fs::create_directories(foreign / name);
    CHECK(runInto(c, foreign, err) != 0);
    CHECK(err.find("is not a defectmap run folder") != std::string::npos);
    if (std::string(name) == "run.log") CHECK(test::slurp(foreign / name) == "my notes\n");
  }
  // A missing scene creates no output folder.
  CHECK(test::runDefectmap("-q run " + (c.dir / "nope.json").string() + " --out " + (c.dir / "never").string(), err) != 0);
  CHECK(err.find("nope.json: does not exist") != std::string::npos);
  CHECK(!fs::exists(c.dir / "never"));
}
