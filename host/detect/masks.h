// Defect masks in the formats segmentation models and annotation tools write, read into one raster per image:
// a 16-bit class bitmask (bit c set = inside a mask of class c; DESIGN.md's nine classes) at the RGB resolution
// or a fraction of it. Readers take streams (tested in memory) and throw MaskError naming the source, the
// line or annotation, and what was expected.
#pragma once
#include <istream>
#include <map>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dm::detect {

class MaskError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The model's class ids or names -> the nine classes. An id or name it does not map is an error.
class ClassMap {
 public:
  // Ids 0..8 and the nine DESIGN.md names map to themselves.
  static ClassMap identity();
  // From the model's names in id order (e.g. a YOLO data.yaml `names:` list) and aliases -> class names.
  static ClassMap fromModelNames(const std::vector<std::string>& modelNames,
                                 const std::map<std::string, std::string>& aliases);
  void mapId(int modelId, int cls);
  void mapName(const std::string& name, int cls);
  int classOfId(int modelId, const std::string& where) const;
  int classOfName(const std::string& name, const std::string& where) const;

 private:
  std::map<int, int> ids_;
  std::map<std::string, int> names_;
};

// One detected or annotated instance: class (0..8), confidence (1 for labels), and its region as polygons in
// pixels (OpenCV coordinates of the full image) and/or a full-resolution CV_8U mask (raster formats).
struct MaskInstance {
  int cls = 0;
  double confidence = 1.0;
  std::vector<std::vector<cv::Point2d>> polygons;
  cv::Mat pixels;
};

enum class YoloLayout {
  Auto,         // an even token count is predict output with confidence; odd is a training label
  Labels,       // cls x1 y1 ... xn yn
  Predict,      // cls x1 y1 ... xn yn conf
  PredictTrack  // cls x1 y1 ... xn yn conf track_id
};

struct YoloOptions {
  YoloLayout layout = YoloLayout::Auto;
  double minConfidence = 0;  // weaker detections are dropped
  double tolerance = 0.01;   // normalized coordinates may stray this far outside [0, 1] (clamped)
};

// YOLO-seg txt (ultralytics): normalized coordinates, x * width / y * height in pixels.
std::vector<MaskInstance> readYoloSeg(std::istream& in, const std::string& source, int width, int height,
                                      const ClassMap& classes, const YoloOptions& options = {});

// A class-index label map (value v: class map id v - offset; `background` and `ignore` values are no mask).
std::vector<MaskInstance> labelMapInstances(const cv::Mat& labels, const std::string& source, const ClassMap& classes,
                                            int offset = 1, int background = 0, int ignore = 255);

// A per-instance binary mask PNG (any non-zero pixel inside) of class `cls` for a width x height image.
MaskInstance binaryMaskInstance(const cv::Mat& mask, int cls, int width, int height, const std::string& source);

// The class-bitmask raster (CV_16U) of instances at `scale` of the full image (width x height), filled with
// OpenCV's fillPoly rules at 1/256-pixel precision, so the same polygon gives the same pixels whoever draws it.
cv::Mat rasterize(const std::vector<MaskInstance>& instances, int width, int height, double scale = 1.0);

}  // namespace dm::detect
