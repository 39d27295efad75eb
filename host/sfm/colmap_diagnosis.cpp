#include "colmap_diagnosis.h"

#include <algorithm>
#include <array>
#include <utility>

namespace dm::sfm {

namespace {

// COLMAP 3.8's messages that say why a step found nothing, and what they mean for the user's images.
constexpr std::array<std::pair<const char*, const char*>, 6> kKnown{{
    {"No good initial image pair found",
     "no image pair with enough matches and enough baseline to start from (the images overlap too little, are "
     "too alike, or have too few features)"},
    {"No images with matches found in the database", "no two images share enough features to be matched"},
    {"No snapshots found", "the mapper found no model"},
    {"Failed to read image", "an image could not be read"},
    {"Camera parameters", "the calibrated camera does not fit the images"},
    {"not enough memory", "COLMAP ran out of memory"},
}};

bool isError(const std::string& l) {
  return l.find("ERROR") != std::string::npos || l.find("Error") != std::string::npos ||
         l.find("Check failed") != std::string::npos || l.find("error:") != std::string::npos ||
         l.rfind("E", 0) == 0 || l.rfind("F", 0) == 0;  // glog: E1217 / F1217 lines
}

}  // namespace

void StepDiagnosis::line(const std::string& text) {
  for (const auto& [message, meaning] : kKnown)
    if (text.find(message) != std::string::npos) known_ = std::string(meaning) + " (COLMAP: \"" + message + "\")";
  if (isError(text)) {
    errors_.push_back(text);
    if (errors_.size() > 8) errors_.erase(errors_.begin());
  }
}

std::string StepDiagnosis::reason() const {
  if (!known_.empty()) return known_;
  if (!errors_.empty()) return "COLMAP said: \"" + errors_.back() + "\"";
  return "";
}

std::string colmapAdvice(const std::string& step) {
  if (step == "feature_extractor")
    return "check that every RGB image opens and that rgb_camera's size is the images' size";
  if (step == "sequential_matcher")
    return "try reconstruct.matcher: exhaustive, or a larger reconstruct.sequential_overlap";
  if (step == "exhaustive_matcher") return "try fewer images per run, or reconstruct.sift_max_image_size lower";
  // the mapper, or a model it could not make
  return "try reconstruct.matcher: exhaustive (frames out of order or a loop), frames with more overlap (every "
         "part seen in at least three), more features (reconstruct.sift_max_image_size up to the image size), or "
         "known poses (a \"poses\" entry or per-frame \"pose\" files in dataset.json, or --sparse MODEL)";
}

std::string nameList(const std::vector<std::string>& names) {
  std::string s;
  const std::size_t shown = std::min<std::size_t>(names.size(), 5);
  for (std::size_t i = 0; i < shown; ++i) s += (i ? ", " : "") + names[i];
  if (shown < names.size()) s += ", ... and " + std::to_string(names.size() - shown) + " more";
  return s;
}

}  // namespace dm::sfm
