// Annotation-tool and dataset formats: COCO instance JSON (polygons, uncompressed and compressed RLE; a full
// dataset file or a results list) and labelme JSON (polygon, rectangle and base64-PNG mask shapes).
#pragma once
#include <cstdint>
#include <istream>
#include <map>
#include <string>
#include <vector>

#include "masks.h"

namespace dm::detect {

// COCO RLE: runs alternating background/foreground, column-major (down each column first).
std::vector<std::uint32_t> cocoRleFromString(const std::string& counts, const std::string& where);
std::string cocoRleToString(const std::vector<std::uint32_t>& counts);
// Decodes runs into a CV_8U mask of height x width (255 inside); throws when the runs do not add up.
cv::Mat cocoRleDecode(const std::vector<std::uint32_t>& counts, int height, int width, const std::string& where);

struct CocoImageMasks {
  std::string key;  // file_name when the file lists images, else the image id
  int width = 0, height = 0;
  std::vector<MaskInstance> instances;
};
// Classes by the COCO categories' names (results lists have no categories: by category_id).
std::vector<CocoImageMasks> readCoco(std::istream& in, const std::string& source, const ClassMap& classes,
                                     double minScore = 0);

struct LabelmeMasks {
  std::string imagePath;
  int width = 0, height = 0;
  std::vector<MaskInstance> instances;
};
// `width`, `height` (when > 0): the image's size; a file declaring another is refused before anything is drawn.
LabelmeMasks readLabelme(std::istream& in, const std::string& source, const ClassMap& classes, int width = 0,
                         int height = 0);

std::vector<std::uint8_t> base64Decode(const std::string& text, const std::string& where);
std::string base64Encode(const std::vector<std::uint8_t>& bytes);

// labelme JSON for instances of a width x height image: one "mask" shape (its bounding box and a base64 PNG
// of the crop) per instance, labelled with its class name, so overlaps survive and readLabelme reads it back.
std::string labelmeJson(const std::vector<MaskInstance>& instances, int width, int height, const std::string& imagePath);

}  // namespace dm::detect
