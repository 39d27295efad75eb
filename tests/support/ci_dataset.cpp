#include "ci_dataset.h"

#include <cstdio>
#include <fstream>
#include <sys/wait.h>
#include <unistd.h>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "synth/synth.h"

namespace dm::test {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Class label maps of the exact defects (value class + 1) from the renderer's instance masks, in gt_labels/,
// and dataset_gt_masks.json using them.
void writeGtMasks(const fs::path& root) {
  json gt = json::parse(std::ifstream(root / "gt.json"));
  std::vector<int> cls;
  for (const auto& e : gt["defects"]) cls.push_back(e["class"].get<int>());
  json ds = json::parse(std::ifstream(root / "dataset.json"));
  fs::create_directories(root / "gt_labels");
  for (auto& f : ds["frames"]) {
    const std::string name = f["name"].get<std::string>();
    const cv::Mat inst = cv::imread((root / "gt_masks" / (name + ".png")).string(), cv::IMREAD_UNCHANGED);
    cv::Mat lab = cv::Mat::zeros(inst.size(), CV_8U);
    for (int y = 0; y < inst.rows; ++y)
      for (int x = 0; x < inst.cols; ++x) {
        const int id = inst.at<std::uint16_t>(y, x);
        if (id > 0) lab.at<uchar>(y, x) = static_cast<uchar>(cls[id - 1] + 1);
      }
    // A crack thinner than the sample spacing leaves gaps in the instance mask; a segmentation model's mask is
    // a connected band a little wider than the crack: grow the crack pixels by one.
    cv::Mat crack = lab == 1, grown;
    cv::dilate(crack, grown, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
    lab.setTo(1, grown & (lab == 0));
    cv::imwrite((root / "gt_labels" / (name + ".png")).string(), lab);
    f.erase("label_map");
    f["masks"] = "gt_labels/" + name + ".png";
  }
  std::ofstream(root / "dataset_gt_masks.json") << ds.dump(1);
}

}  // namespace

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

CiDataset ciDataset(int width, int height, int depthSize, bool gtMasks, std::uint64_t seed, const std::string& trajectory) {
  static std::mutex mu;
  std::lock_guard lock(mu);
  const fs::path base = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "datasets";
  const fs::path root = base / ("ci-" + std::to_string(width) + "x" + std::to_string(height) + "-" + std::to_string(depthSize) +
                                "-s" + std::to_string(seed) + (gtMasks ? "-gt" : "") + "-" + trajectory);
  if (!fs::exists(root / "dataset.json")) {
    // Tests run in parallel processes: build in a private folder, then rename it into place (the first wins).
    const fs::path tmp = base / (root.filename().string() + ".tmp" + std::to_string(::getpid()));
    fs::remove_all(tmp);
    fs::create_directories(base);
    synth::SynthOptions o;
    o.preset = "ci";
    o.seed = seed;
    o.rgbWidth = width;
    o.rgbHeight = height;
    o.depthWidth = depthSize;
    o.depthHeight = depthSize;
    o.rgbSamples = 4;
    o.trajectory.kind = trajectory;
    synth::generateDataset(synth::withPresetDefaults(o), tmp, {});
    if (gtMasks) writeGtMasks(tmp);
    std::error_code ec;
    fs::rename(tmp, root, ec);
    if (ec) fs::remove_all(tmp);  // another process got there first
  }
  return {root, gtMasks ? root / "dataset_gt_masks.json" : root / "dataset.json", root / "gt.json"};
}

int runDefectmap(const std::string& args, std::string& err, const std::string& stdoutFile) {
  const fs::path errFile = fs::temp_directory_path() / ("dm_cli_err_" + std::to_string(::getpid()) + ".txt");
  const std::string cmd = std::string(DEFECTMAP_BIN) + " " + args + " >" + stdoutFile + " 2>" + errFile.string();
  const int rc = std::system(cmd.c_str());
  std::ifstream in(errFile);
  std::stringstream s;
  s << in.rdbuf();
  err = s.str();
  fs::remove(errFile);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace dm::test
