// `defectmap tiles split|merge`: Crop Mode (paper 000 §2.2). split cuts every frame of a dataset into a grid
// of overlapping tiles for the user's detector and lists them in tiles.json; merge reads the detector's
// per-tile predictions (any supported format, named after the tile) and writes full-image masks merged by
// union, as labelme JSON (overlaps kept), with a dataset.json that uses them.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "commands.h"
#include "detect/annotations.h"
#include "detect/frame_masks.h"
#include "detect/tiles.h"
#include "io/atomic_write.h"
#include "io/dataset.h"
#include "io/format_error.h"

namespace dm::cli {

namespace fs = std::filesystem;
using nlohmann::json;

Handler addTiles(CLI::App& app) {
  auto* cmd = app.add_subcommand("tiles", "Crop Mode: cut frames into overlapping tiles for a detector, merge its tile masks back");
  cmd->require_subcommand(1);
  auto* split = cmd->add_subcommand("split", "Write each frame's tiles and tiles.json");
  auto* merge = cmd->add_subcommand("merge", "Merge per-tile predictions into full-image masks (union) and a dataset.json using them");
  cmd->footer("Example:\n  defectmap tiles split site --grid 2x3 --overlap 64 --out site-tiles\n"
              "  defectmap tiles merge site --tiles site-tiles --pred yolo-out --out site-merged");
  split->footer("Example:\n  defectmap tiles split site --grid 2x3 --overlap 64 --out site-tiles");
  merge->footer("Example:\n  defectmap tiles merge site --tiles site-tiles --pred yolo-out --out site-merged --min-confidence 0.25");
  struct Args {
    std::string scene, out, grid = "2x2", tiles, pred;
    int overlap = 64;
    double minConfidence = 0;
  };
  auto a = std::make_shared<Args>();
  for (auto* c : {split, merge}) c->add_option("SCENE", a->scene, "dataset.json, or the folder holding it")->required();
  split->add_option("--grid", a->grid, "rows x columns, e.g. 2x3")->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& g) {
            return std::regex_match(g, std::regex(R"((\d+)[xX](\d+))")) ? std::string() : "expected ROWSxCOLS, e.g. 2x3";
          },
          "RxC"));
  split->add_option("--overlap", a->overlap, "pixels each tile reaches into its neighbours")->capture_default_str();
  split->add_option("--out", a->out, "folder for the tiles and tiles.json (must not exist)")->required();
  merge->add_option("--tiles", a->tiles, "the folder tiles split wrote (tiles.json)")->required();
  merge->add_option("--pred", a->pred, "the detector's predictions, one file per tile named after the tile image (.txt/.json/.png)")->required();
  merge->add_option("--out", a->out, "folder for the merged masks and the new dataset.json (must not exist)")->required();
  merge->add_option("--min-confidence", a->minConfidence, "drop weaker detections")->capture_default_str();
  return [=] {
    const io::Dataset ds = io::loadDataset(a->scene);
    if (fs::exists(a->out)) throw std::runtime_error(a->out + ": exists; give a new folder");
    if (split->parsed()) {
      std::smatch m;
      if (!std::regex_match(a->grid, m, std::regex(R"((\d+)[xX](\d+))")))
        throw UsageError("--grid '" + a->grid + "': expected ROWSxCOLS, e.g. 2x3");
      const int rows = std::stoi(m[1]), cols = std::stoi(m[2]);
      const auto grid = detect::tileGrid(ds.rgb.width, ds.rgb.height, rows, cols, a->overlap);
      const fs::path tmp = fs::path(a->out).string() + ".partial";
      fs::remove_all(tmp);
      fs::create_directories(tmp / "tiles");
      json j = {{"format", "defectmap-tiles"}, {"version", 1}, {"scene", fs::absolute(ds.file).string()}, {"grid", {rows, cols}},
                {"overlap", a->overlap}, {"image_width", ds.rgb.width}, {"image_height", ds.rgb.height}, {"tiles", json::array()}};
      for (const auto& f : ds.frames) {
        const cv::Mat img = cv::imread(f.rgb.string(), cv::IMREAD_COLOR);
        if (img.empty()) throw io::FormatError(f.rgb.string() + ": cannot be read as an image (missing or corrupt)");
        if (img.cols != ds.rgb.width || img.rows != ds.rgb.height)
          throw io::FormatError(f.rgb.string() + ": not the RGB camera's size");
        for (const auto& t : grid) {
          const std::string name = f.name + "_r" + std::to_string(t.row) + "c" + std::to_string(t.col) + ".png";
          if (!cv::imwrite((tmp / "tiles" / name).string(), img(t.rect))) throw std::runtime_error("cannot write " + name);
          j["tiles"].push_back({{"frame", f.name}, {"image", "tiles/" + name}, {"row", t.row}, {"col", t.col},
                                {"x", t.rect.x}, {"y", t.rect.y}, {"width", t.rect.width}, {"height", t.rect.height}});
        }
      }
      io::writeAtomic(tmp / "tiles.json", j.dump(1));
      fs::rename(tmp, a->out);
      std::printf("tiles: %zu tiles of %zu frames in %s\n", j["tiles"].size(), ds.frames.size(), a->out.c_str());
      return 0;
    }
    // merge
    std::ifstream in(fs::path(a->tiles) / "tiles.json");
    if (!in) throw io::FormatError(a->tiles + "/tiles.json: cannot be opened");
    const json tj = json::parse(in);
    auto classes = ds.modelClassNames.empty() && ds.classAliases.empty()
                       ? detect::ClassMap::identity()
                       : detect::ClassMap::fromModelNames(ds.modelClassNames, ds.classAliases);
    std::map<std::string, std::vector<detect::TilePrediction>> byFrame;
    int found = 0;
    for (const auto& t : tj.at("tiles")) {
      detect::TilePrediction p;
      p.tile.row = t.at("row").get<int>();
      p.tile.col = t.at("col").get<int>();
      p.tile.rect = cv::Rect(t.at("x").get<int>(), t.at("y").get<int>(), t.at("width").get<int>(), t.at("height").get<int>());
      const std::string stem = fs::path(t.at("image").get<std::string>()).stem().string();
      for (const char* ext : {".txt", ".json", ".png"}) {
        const fs::path f = fs::path(a->pred) / (stem + ext);
        if (!fs::exists(f)) continue;
        detect::MaskReadOptions mo;
        mo.minConfidence = a->minConfidence;
        p.instances = detect::readFrameMasks(f, p.tile.rect.width, p.tile.rect.height, classes, mo);
        ++found;
        break;
      }
      byFrame[t.at("frame").get<std::string>()].push_back(std::move(p));
    }
    if (found == 0) throw std::runtime_error(a->pred + ": no prediction file matches a tile (expected e.g. " +
                                             fs::path(tj["tiles"][0]["image"].get<std::string>()).stem().string() + ".txt)");
    const fs::path tmp = fs::path(a->out).string() + ".partial";
    fs::remove_all(tmp);
    fs::create_directories(tmp / "masks");
    std::ifstream dsIn(ds.file);
    json dj = json::parse(dsIn);
    if (!dj["frames"].is_array()) throw std::runtime_error(ds.file.string() + ": merge needs a frame list (not patterns)");
    for (std::size_t i = 0; i < ds.frames.size(); ++i) {
      const auto& f = ds.frames[i];
      const auto merged = detect::mergeTiles(byFrame[f.name], ds.rgb.width, ds.rgb.height);
      io::writeAtomic(tmp / "masks" / (f.name + ".json"), detect::labelmeJson(merged, ds.rgb.width, ds.rgb.height, f.rgb.string()));
      auto& fr = dj["frames"][i];
      fr["rgb"] = fs::absolute(f.rgb).string();
      fr["depth"] = fs::absolute(f.depth).string();
      fr.erase("label_map");
      fr["masks"] = "masks/" + f.name + ".json";
    }
    for (const char* key : {"calibration", "poses"})
      if (dj.contains(key) && dj[key].contains("path")) dj[key]["path"] = fs::absolute(ds.root / dj[key]["path"].get<std::string>()).string();
    for (const char* key : {"rgb_camera", "depth_camera"})
      if (dj.contains(key) && dj[key].is_object())
        for (const char* f : {"k_file", "open3d"})
          if (dj[key].contains(f)) dj[key][f] = fs::absolute(ds.root / dj[key][f].get<std::string>()).string();
    io::writeAtomic(tmp / "dataset.json", dj.dump(1));
    fs::rename(tmp, a->out);
    std::printf("tiles: merged %d tile predictions of %zu frames; run with %s/dataset.json\n", found, ds.frames.size(), a->out.c_str());
    return 0;
  };
}

}  // namespace dm::cli
