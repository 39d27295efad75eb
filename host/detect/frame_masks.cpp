#include "frame_masks.h"

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "io/format_error.h"
#include "io/image_file.h"

namespace dm::detect {

namespace fs = std::filesystem;

std::vector<MaskInstance> readFrameMasks(const fs::path& file, int width, int height, const ClassMap& classes,
                                         const MaskReadOptions& o) {
  const std::string ext = file.extension().string();
  std::vector<MaskInstance> out;
  if (ext == ".txt") {
    std::ifstream in(file);
    if (!in) throw MaskError(file.string() + ": cannot be opened");
    YoloOptions yo = o.yolo;
    yo.minConfidence = std::max(yo.minConfidence, o.minConfidence);
    out = readYoloSeg(in, file.string(), width, height, classes, yo);
  } else if (ext == ".json") {
    std::ifstream in(file);
    if (!in) throw MaskError(file.string() + ": cannot be opened");
    auto lm = readLabelme(in, file.string(), classes, width, height);
    out = std::move(lm.instances);
  } else if (ext == ".png") {
    cv::Mat m;
    try {
      m = io::readImage(file, cv::IMREAD_UNCHANGED);
    } catch (const io::FormatError& e) {
      throw MaskError(e.what());
    }
    if (m.channels() != 1) throw MaskError(file.string() + ": a label map must have one channel");
    if (m.cols != width || m.rows != height)
      throw MaskError(file.string() + ": label map is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                      ", the RGB image is " + std::to_string(width) + "x" + std::to_string(height));
    out = labelMapInstances(m, file.string(), classes);
  } else {
    throw MaskError(file.string() + ": unknown mask format '" + ext + "' (.txt YOLO-seg, .json labelme, .png label map)");
  }
  std::erase_if(out, [&](const MaskInstance& m) { return m.confidence < o.minConfidence; });
  return out;
}

std::map<std::string, std::vector<MaskInstance>> cocoIndex(const fs::path& file, const ClassMap& classes, double minScore) {
  std::ifstream in(file);
  if (!in) throw MaskError(file.string() + ": cannot be opened");
  std::map<std::string, std::vector<MaskInstance>> out;
  for (auto& im : readCoco(in, file.string(), classes, minScore)) out[im.key] = std::move(im.instances);
  return out;
}

}  // namespace dm::detect
