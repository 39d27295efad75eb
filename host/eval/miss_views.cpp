#include "miss_views.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>

namespace dm::eval {

namespace fs = std::filesystem;

// The label maps' values that are no mask, as detect::labelMapInstances reads them.
constexpr std::uint8_t kBackground = 0, kIgnore = 255;

std::map<int, MissViews> missViews(const fs::path& sceneDir, const std::vector<int>& ids, const std::vector<int>& cls,
                                   double minCover) {
  std::map<int, MissViews> out;
  const fs::path truthDir = sceneDir / "gt_masks", maskDir = sceneDir / "masks";
  std::error_code ec;
  if (ids.empty() || !fs::is_directory(truthDir, ec) || !fs::is_directory(maskDir, ec)) return out;
  std::vector<fs::path> frames;
  for (const auto& e : fs::directory_iterator(truthDir, ec))
    if (e.path().extension() == ".png") frames.push_back(e.path());
  std::sort(frames.begin(), frames.end());
  const int maxId = *std::max_element(ids.begin(), ids.end());
  std::vector<int> slot(static_cast<std::size_t>(maxId) + 2, -1);  // by value in the instance image (id + 1)
  for (std::size_t k = 0; k < ids.size(); ++k)
    if (ids[k] >= 0) slot[static_cast<std::size_t>(ids[k]) + 1] = static_cast<int>(k);
  for (int id : ids) out[id];
  for (const auto& f : frames) {
    const cv::Mat truth = cv::imread(f.string(), cv::IMREAD_UNCHANGED);
    const cv::Mat mask = cv::imread((maskDir / f.filename()).string(), cv::IMREAD_UNCHANGED);
    if (truth.empty() || mask.empty() || truth.size() != mask.size() || truth.type() != CV_16U || mask.type() != CV_8U)
      continue;
    std::vector<int> pixels(ids.size(), 0), covered(ids.size(), 0), ownClass(ids.size(), 0);
    for (int y = 0; y < truth.rows; ++y) {
      const auto* t = truth.ptr<std::uint16_t>(y);
      const auto* m = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < truth.cols; ++x) {
        if (t[x] == 0 || t[x] >= slot.size() || slot[t[x]] < 0) continue;
        const int k = slot[t[x]];
        ++pixels[k];
        if (m[x] == kBackground || m[x] == kIgnore) continue;
        ++covered[k];
        ownClass[k] += m[x] == cls[k] + 1;
      }
    }
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (pixels[k] == 0) continue;
      MissViews& v = out[ids[k]];
      ++v.holding;
      if (covered[k] < minCover * pixels[k]) continue;
      ++v.detected;
      v.withClass += 2 * ownClass[k] > covered[k];
    }
  }
  return out;
}

}  // namespace dm::eval
