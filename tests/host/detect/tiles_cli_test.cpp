// `defectmap tiles split` then `merge` on a synthetic dataset: predictions cut to the tiles (the frames'
// label maps cropped like the images) merge back into exactly the untiled masks.
#include <catch2/catch_test_macros.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "detect/frame_masks.h"
#include "io/dataset.h"
#include "support/ci_dataset.h"

using namespace dm;
namespace fs = std::filesystem;
using nlohmann::json;

TEST_CASE("tiles split and merge give back the untiled masks", "[tiles][cli]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  const fs::path dir = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "tiles-cli";
  fs::remove_all(dir);
  fs::create_directories(dir / "pred");
  // Frames with label-map masks, so a tile's prediction is a crop of the frame's mask.
  json dj = json::parse(std::ifstream(d.datasetJson));
  for (auto& f : dj["frames"]) {
    f["masks"] = f["label_map"];
    f.erase("label_map");
  }
  for (auto& f : dj["frames"])
    for (const char* k : {"rgb", "depth", "masks"}) f[k] = (d.root / f[k].get<std::string>()).string();
  dj["poses"]["path"] = (d.root / dj["poses"]["path"].get<std::string>()).string();
  std::ofstream(dir / "dataset_labelmaps.json") << dj.dump(1);
  std::string err;
  REQUIRE(test::runDefectmap("tiles split " + (dir / "dataset_labelmaps.json").string() + " --grid 2x3 --overlap 20 --out " +
                                 (dir / "tiles").string(), err) == 0);
  const json tj = json::parse(std::ifstream(dir / "tiles" / "tiles.json"));
  REQUIRE(tj["tiles"].size() == 18u * 6u);
  for (const auto& t : tj["tiles"]) {
    const cv::Mat tileImg = cv::imread((dir / "tiles" / t["image"].get<std::string>()).string());
    CHECK(tileImg.cols == t["width"].get<int>());
    const cv::Mat labels = cv::imread((d.root / "masks" / (t["frame"].get<std::string>() + ".png")).string(), cv::IMREAD_UNCHANGED);
    const cv::Rect r(t["x"].get<int>(), t["y"].get<int>(), t["width"].get<int>(), t["height"].get<int>());
    cv::imwrite((dir / "pred" / (fs::path(t["image"].get<std::string>()).stem().string() + ".png")).string(), labels(r));
  }
  REQUIRE(test::runDefectmap("tiles merge " + (dir / "dataset_labelmaps.json").string() + " --tiles " + (dir / "tiles").string() +
                                 " --pred " + (dir / "pred").string() + " --out " + (dir / "merged").string(), err) == 0);
  const auto original = io::loadDataset(dir / "dataset_labelmaps.json");
  const auto merged = io::loadDataset(dir / "merged" / "dataset.json");
  REQUIRE(merged.frames.size() == original.frames.size());
  const auto classes = detect::ClassMap::identity();
  for (std::size_t i = 0; i < merged.frames.size(); ++i) {
    const cv::Mat a = detect::rasterize(detect::readFrameMasks(original.frames[i].masks, 256, 144, classes), 256, 144);
    const cv::Mat b = detect::rasterize(detect::readFrameMasks(merged.frames[i].masks, 256, 144, classes), 256, 144);
    CHECK(cv::countNonZero(a != b) == 0);
  }
  // A second split into the same folder is refused.
  CHECK(test::runDefectmap("tiles split " + (dir / "dataset_labelmaps.json").string() + " --out " + (dir / "tiles").string(), err) != 0);
  CHECK(err.find("exists") != std::string::npos);
}
