#include "masks.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "core/classes.h"

namespace dm::detect {

ClassMap ClassMap::identity() {
  ClassMap m;
  for (int c = 0; c < kClassCount; ++c) {
    m.ids_[c] = c;
    m.names_[std::string(kClassNames[c])] = c;
  }
  return m;
}

ClassMap ClassMap::fromModelNames(const std::vector<std::string>& modelNames,
                                  const std::map<std::string, std::string>& aliases) {
  ClassMap m;
  for (std::size_t id = 0; id < modelNames.size(); ++id) {
    const std::string& name = modelNames[id];
    const auto alias = aliases.find(name);
    const std::string target = alias != aliases.end() ? alias->second : name;
    const auto cls = classIndex(target);
    if (!cls) continue;  // unmapped model classes are an error only when a mask uses them
    m.ids_[static_cast<int>(id)] = *cls;
    m.names_[name] = *cls;
  }
  return m;
}

void ClassMap::mapId(int modelId, int cls) { ids_[modelId] = cls; }
void ClassMap::mapName(const std::string& name, int cls) { names_[name] = cls; }

int ClassMap::classOfId(int id, const std::string& where) const {
  const auto it = ids_.find(id);
  if (it == ids_.end())
    throw MaskError(where + ": class id " + std::to_string(id) +
                    " is not mapped to a defect class (map it in the config)");
  return it->second;
}

int ClassMap::classOfName(const std::string& name, const std::string& where) const {
  const auto it = names_.find(name);
  if (it == names_.end())
    throw MaskError(where + ": class '" + name + "' is not mapped to a defect class (map it in the config)");
  return it->second;
}

std::vector<MaskInstance> readYoloSeg(std::istream& in, const std::string& source, int width, int height,
                                      const ClassMap& classes, const YoloOptions& o) {
  if (width <= 0 || height <= 0)
    throw MaskError(source + ": image size " + std::to_string(width) + "x" + std::to_string(height) +
                    " is not positive");
  std::vector<MaskInstance> out;
  std::string line;
  for (int lineNo = 1; std::getline(in, line); ++lineNo) {
    const std::string where = source + ":" + std::to_string(lineNo);
    std::istringstream fields(line);
    std::vector<double> v;
    std::string tok, classToken;
    while (fields >> tok) {
      if (classToken.empty()) classToken = tok.substr(0, 32);
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0' || !std::isfinite(x))
        throw MaskError(where + ": '" + tok.substr(0, 32) + "' is not a number");
      v.push_back(x);
    }
    if (v.empty()) continue;  // blank line
    YoloLayout layout = o.layout;
    if (layout == YoloLayout::Auto) layout = v.size() % 2 == 0 ? YoloLayout::Predict : YoloLayout::Labels;
    const std::size_t extra = layout == YoloLayout::Labels ? 0 : layout == YoloLayout::Predict ? 1 : 2;
    if (v.size() < 1 + extra || (v.size() - 1 - extra) % 2 != 0)
      throw MaskError(
          where + ": " + std::to_string(v.size() - 1) + " values after the class id; expected x y pairs" +
          (extra ? " then " + std::string(extra == 1 ? "a confidence" : "a confidence and a track id") : ""));
    const std::size_t pairs = (v.size() - 1 - extra) / 2;
    if (pairs < 3) throw MaskError(where + ": a polygon needs at least 3 points, got " + std::to_string(pairs));
    if (v[0] != std::floor(v[0]) || v[0] < 0)
      throw MaskError(where + ": class id '" + classToken + "' is not a non-negative integer");
    if (v[0] > 65535) throw MaskError(where + ": class id '" + classToken + "' is out of range (0..65535)");
    MaskInstance inst;
    inst.cls = classes.classOfId(static_cast<int>(v[0]), where);
    if (extra) {
      inst.confidence = v[1 + 2 * pairs];
      if (!(inst.confidence >= 0 && inst.confidence <= 1))
        throw MaskError(where + ": confidence " + std::to_string(inst.confidence) + " is outside [0, 1]");
    }
    if (inst.confidence < o.minConfidence) continue;
    std::vector<cv::Point2d> poly;
    for (std::size_t k = 0; k < pairs; ++k) {
      double x = v[1 + 2 * k], y = v[2 + 2 * k];
      if (x < -o.tolerance || x > 1 + o.tolerance || y < -o.tolerance || y > 1 + o.tolerance)
        throw MaskError(where + ": point " + std::to_string(k + 1) + " (" + std::to_string(x) + ", " +
                        std::to_string(y) + ") is outside the normalized range [0, 1]");
      x = std::clamp(x, 0.0, 1.0);
      y = std::clamp(y, 0.0, 1.0);
      poly.emplace_back(x * width, y * height);
    }
    inst.polygons.push_back(std::move(poly));
    out.push_back(std::move(inst));
  }
  if (in.bad()) throw MaskError(source + ": read error");
  return out;
}

std::vector<MaskInstance> labelMapInstances(const cv::Mat& labels, const std::string& source, const ClassMap& classes,
                                            int offset, int background, int ignore) {
  if (labels.empty() || labels.channels() != 1 || (labels.depth() != CV_8U && labels.depth() != CV_16U))
    throw MaskError(source + ": a label map must be a single-channel 8- or 16-bit image");
  cv::Mat l;
  labels.convertTo(l, CV_32S);
  std::map<int, cv::Mat> byValue;
  for (int y = 0; y < l.rows; ++y)
    for (int x = 0; x < l.cols; ++x) {
      const int v = l.at<int>(y, x);
      if (v == background || v == ignore) continue;
      auto [it, fresh] = byValue.try_emplace(v);
      if (fresh) it->second = cv::Mat::zeros(l.size(), CV_8U);
      it->second.at<std::uint8_t>(y, x) = 255;
    }
  std::vector<MaskInstance> out;
  for (auto& [value, mask] : byValue) {
    MaskInstance inst;
    inst.cls = classes.classOfId(value - offset, source + ": label value " + std::to_string(value));
    inst.pixels = std::move(mask);
    out.push_back(std::move(inst));
  }
  return out;
}

MaskInstance binaryMaskInstance(const cv::Mat& mask, int cls, int width, int height, const std::string& source) {
  if (mask.empty() || mask.channels() != 1 || (mask.depth() != CV_8U && mask.depth() != CV_16U))
    throw MaskError(source + ": a binary mask must be a single-channel 8- or 16-bit image");
  if (mask.cols != width || mask.rows != height)
    throw MaskError(source + ": mask is " + std::to_string(mask.cols) + "x" + std::to_string(mask.rows) +
                    ", the image " + std::to_string(width) + "x" + std::to_string(height));
  if (cls < 0 || cls > 8)
    throw MaskError(source + ": class " + std::to_string(cls) + " is not one of the nine classes");
  MaskInstance m;
  m.cls = cls;
  m.pixels = mask > 0;
  return m;
}

cv::Mat rasterize(const std::vector<MaskInstance>& instances, int width, int height, double scale) {
  if (!(scale > 0 && scale <= 1)) throw MaskError("rasterize: scale must be in (0, 1]");
  const int w = std::max(1, static_cast<int>(std::lround(width * scale))),
            h = std::max(1, static_cast<int>(std::lround(height * scale)));
  cv::Mat bits = cv::Mat::zeros(h, w, CV_16U);
  constexpr int kShift = 8;
  for (const MaskInstance& inst : instances) {
    cv::Mat one = cv::Mat::zeros(h, w, CV_8U);
    std::vector<std::vector<cv::Point>> polys;
    for (const auto& poly : inst.polygons) {
      polys.emplace_back();
      for (const auto& p : poly)  // OpenCV pixel coordinates scaled with their centres kept consistent
        polys.back().emplace_back(static_cast<int>(std::lround(((p.x + 0.5) * scale - 0.5) * (1 << kShift))),
                                  static_cast<int>(std::lround(((p.y + 0.5) * scale - 0.5) * (1 << kShift))));
    }
    cv::fillPoly(one, polys, 255, cv::LINE_8, kShift);
    if (!inst.pixels.empty()) {
      if (inst.pixels.cols != width || inst.pixels.rows != height)
        throw MaskError("rasterize: a raster mask of " + std::to_string(inst.pixels.cols) + "x" +
                        std::to_string(inst.pixels.rows) + " for a " + std::to_string(width) + "x" +
                        std::to_string(height) + " image");
      cv::Mat scaled;
      if (w == width && h == height)
        scaled = inst.pixels;
      else
        cv::resize(inst.pixels, scaled, cv::Size(w, h), 0, 0, cv::INTER_AREA);  // any coverage counts below
      one |= scaled > 0;
    }
    cv::bitwise_or(bits, cv::Scalar(1u << inst.cls), bits, one);
  }
  return bits;
}

}  // namespace dm::detect
