// A frame's mask file, in whichever supported format its extension says: YOLO-seg .txt, labelme .json, or a
// PNG class-index label map (value = class id + 1, 0 background, 255 ignore). COCO files cover many images
// and are read once per dataset (cocoIndex). Throws MaskError naming the file.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "annotations.h"
#include "masks.h"

namespace dm::detect {

struct MaskReadOptions {
  YoloOptions yolo;
  double minConfidence = 0;  // all formats: weaker detections are dropped
};

std::vector<MaskInstance> readFrameMasks(const std::filesystem::path& file, int width, int height,
                                         const ClassMap& classes, const MaskReadOptions& options = {});

// COCO: instances per image file name (and per image id as a string).
std::map<std::string, std::vector<MaskInstance>> cocoIndex(const std::filesystem::path& file, const ClassMap& classes,
                                                           double minScore = 0);

}  // namespace dm::detect
