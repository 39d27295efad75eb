#include "annotations.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/classes.h"
#include "io/json_int.h"

namespace dm::detect {

using nlohmann::json;

std::vector<std::uint32_t> cocoRleFromString(const std::string& s, const std::string& where) {
  std::vector<std::uint32_t> counts;
  std::vector<std::int64_t> raw;
  std::size_t p = 0;
  while (p < s.size()) {
    std::int64_t x = 0;
    int k = 0;
    bool more = true;
    while (more) {
      if (p >= s.size()) throw MaskError(where + ": compressed RLE ends inside a number");
      const int c = static_cast<unsigned char>(s[p]) - 48;
      if (c < 0 || c > 63 || k > 6)
        throw MaskError(where + ": compressed RLE has an invalid character at " + std::to_string(p));
      x |= static_cast<std::int64_t>(c & 0x1f) << (5 * k);
      more = c & 0x20;
      ++p;
      ++k;
      if (!more && (c & 0x10)) x |= -(std::int64_t(1) << (5 * k));  // sign extension
    }
    if (raw.size() > 2) x += raw[raw.size() - 2];  // deltas after the first three runs
    if (x < 0 || x > 0xffffffffll) throw MaskError(where + ": compressed RLE decodes to a run of " + std::to_string(x));
    raw.push_back(x);
  }
  counts.assign(raw.begin(), raw.end());
  return counts;
}

std::string cocoRleToString(const std::vector<std::uint32_t>& counts) {
  std::string s;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    std::int64_t x = counts[i];
    if (i > 2) x -= counts[i - 2];
    bool more = true;
    while (more) {
      int c = static_cast<int>(x & 0x1f);
      x >>= 5;  // arithmetic
      more = (c & 0x10) ? x != -1 : x != 0;
      if (more) c |= 0x20;
      s.push_back(static_cast<char>(c + 48));
    }
  }
  return s;
}

cv::Mat cocoRleDecode(const std::vector<std::uint32_t>& counts, int h, int w, const std::string& where) {
  if (h <= 0 || w <= 0)
    throw MaskError(where + ": RLE size " + std::to_string(h) + "x" + std::to_string(w) + " is not positive");
  std::uint64_t total = 0;
  for (auto c : counts) total += c;
  if (total != static_cast<std::uint64_t>(h) * w)
    throw MaskError(where + ": RLE runs cover " + std::to_string(total) + " pixels, the size " + std::to_string(h) +
                    "x" + std::to_string(w) + " has " + std::to_string(std::uint64_t(h) * w));
  cv::Mat m = cv::Mat::zeros(h, w, CV_8U);
  std::uint64_t at = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (i % 2 == 1)
      for (std::uint64_t k = at; k < at + counts[i]; ++k)
        m.at<std::uint8_t>(static_cast<int>(k % h), static_cast<int>(k / h)) = 255;
    at += counts[i];
  }
  return m;
}

namespace {

std::vector<std::vector<cv::Point2d>> cocoPolygons(const json& seg, const std::string& where) {
  std::vector<std::vector<cv::Point2d>> out;
  for (const auto& poly : seg) {
    if (!poly.is_array() || poly.size() % 2 != 0)
      throw MaskError(where + ": a polygon needs an even number of coordinates");
    if (poly.size() < 6)
      throw MaskError(where + ": a polygon needs at least 3 points, got " + std::to_string(poly.size() / 2));
    std::vector<cv::Point2d> p;
    for (std::size_t k = 0; k < poly.size(); k += 2) {
      if (!poly[k].is_number() || !poly[k + 1].is_number())
        throw MaskError(where + ": polygon coordinates must be numbers");
      // COCO pixel coordinates have the origin at the top-left corner of the top-left pixel.
      p.emplace_back(poly[k].get<double>() - 0.5, poly[k + 1].get<double>() - 0.5);
    }
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

namespace {
// Wrong types or missing keys deep in a file surface as json exceptions: one clear error naming the file.
template <class F>
auto withJsonErrors(const std::string& source, F&& f) {
  try {
    return f();
  } catch (const json::exception& e) {
    throw MaskError(source + ": unexpected structure (" + std::string(e.what()).substr(0, 160) + ")");
  }
}

json parseJson(std::istream& in, const std::string& source) {
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw MaskError(source + ": not valid JSON (" + std::string(e.what()).substr(0, 120) + ")");
  }
}
}  // namespace

std::vector<CocoImageMasks> readCoco(std::istream& in, const std::string& source, const ClassMap& classes,
                                     double minScore) {
  return withJsonErrors(source, [&] {
    const json j = parseJson(in, source);
    const bool results = j.is_array();
    if (!results && (!j.is_object() || !j.contains("annotations")))
      throw MaskError(source + ": expected a COCO file with \"annotations\" or a results list");
    std::map<std::int64_t, std::string> categoryName;
    std::map<std::int64_t, CocoImageMasks> images;
    if (!results) {
      for (const auto& c : j.value("categories", json::array()))
        categoryName[c.at("id").get<std::int64_t>()] = c.value("name", "");
      for (const auto& im : j.value("images", json::array())) {
        CocoImageMasks m;
        m.key = im.value("file_name", std::to_string(im.at("id").get<std::int64_t>()));
        auto side = [&](const char* key) {
          if (!im.contains(key)) return 0;
          const auto v = io::imageSide(im[key]);
          if (!v) throw MaskError(source + ": image " + m.key + ": " + key + " " + im[key].dump() + " is not an image side (1..65535)");
          return *v;
        };
        m.width = side("width");
        m.height = side("height");
        images[im.at("id").get<std::int64_t>()] = m;
      }
    }
    const json& anns = results ? j : j.at("annotations");
    for (const auto& a : anns) {
      const std::string where = source + ": annotation " + (a.contains("id") ? a["id"].dump() : "(no id)");
      if (!a.contains("image_id") || !a.contains("category_id") || !a.contains("segmentation"))
        throw MaskError(where + ": needs image_id, category_id and segmentation");
      const std::int64_t imageId = a["image_id"].get<std::int64_t>();
      const std::int64_t cat = a["category_id"].get<std::int64_t>();
      auto it = images.find(imageId);
      if (it == images.end()) {
        if (!results) throw MaskError(where + ": image_id " + std::to_string(imageId) + " is not in \"images\"");
        it = images.emplace(imageId, CocoImageMasks{std::to_string(imageId), 0, 0, {}}).first;
      }
      MaskInstance inst;
      inst.cls = categoryName.count(cat) ? classes.classOfName(categoryName[cat], where)
                                         : classes.classOfId(static_cast<int>(cat), where);
      inst.confidence = a.value("score", 1.0);
      if (inst.confidence < minScore) continue;
      const json& seg = a["segmentation"];
      if (seg.is_array()) {
        inst.polygons = cocoPolygons(seg, where);
      } else if (seg.is_object() && seg.contains("counts") && seg.contains("size")) {
        const auto hs = io::imageSide(seg["size"].at(0)), ws = io::imageSide(seg["size"].at(1));
        if (!hs || !ws) throw MaskError(where + ": RLE size " + seg["size"].dump() + " is not two image sides (1..65535)");
        const int h = *hs, w = *ws;
        if (it->second.width && (w != it->second.width || h != it->second.height))
          throw MaskError(where + ": RLE size " + std::to_string(w) + "x" + std::to_string(h) +
                          " disagrees with the image's " + std::to_string(it->second.width) + "x" +
                          std::to_string(it->second.height));
        it->second.width = w;
        it->second.height = h;
        std::vector<std::uint32_t> counts;
        if (seg["counts"].is_string())
          counts = cocoRleFromString(seg["counts"].get<std::string>(), where);
        else
          for (const auto& c : seg["counts"]) {
            if (!c.is_number_unsigned())
              throw MaskError(where + ": uncompressed RLE counts must be non-negative integers");
            counts.push_back(c.get<std::uint32_t>());
          }
        inst.pixels = cocoRleDecode(counts, h, w, where);
      } else {
        throw MaskError(where + ": segmentation must be polygons or an RLE {counts, size}");
      }
      it->second.instances.push_back(std::move(inst));
    }
    std::vector<CocoImageMasks> out;
    for (auto& [id, m] : images) out.push_back(std::move(m));
    return out;
  });
}

std::vector<std::uint8_t> base64Decode(const std::string& text, const std::string& where) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (char c : text) {
    if (c == '=' || c == '\n' || c == '\r') continue;
    const int v = value(c);
    if (v < 0) throw MaskError(where + ": invalid base64 character");
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xff));
    }
  }
  return out;
}

LabelmeMasks readLabelme(std::istream& in, const std::string& source, const ClassMap& classes, int width,
                         int height) {
  return withJsonErrors(source, [&] {
    const json j = parseJson(in, source);
    if (!j.is_object() || !j.contains("shapes") || !j.contains("imageWidth") || !j.contains("imageHeight"))
      throw MaskError(source + ": expected a labelme file with shapes, imageWidth and imageHeight");
    LabelmeMasks out;
    out.imagePath = j.value("imagePath", "");
    auto side = [&](const char* key) {
      const json& v = j.at(key);
      if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 65535)
        throw MaskError(source + ": " + key + " " + v.dump() + " is not an image side (an integer in 1..65535)");
      return v.get<int>();
    };
    out.width = side("imageWidth");
    out.height = side("imageHeight");
    // Checked before any shape is drawn: a mask is allocated at the declared size.
    if ((width > 0 && out.width != width) || (height > 0 && out.height != height))
      throw MaskError(source + ": labelme image is " + std::to_string(out.width) + "x" + std::to_string(out.height) +
                      ", the RGB image is " + std::to_string(width) + "x" + std::to_string(height));
    int index = 0;
    for (const auto& s : j.at("shapes")) {
      const std::string where = source + ": shape " + std::to_string(index++);
      const std::string type = s.value("shape_type", "polygon");
      MaskInstance inst;
      inst.cls = classes.classOfName(s.value("label", ""), where);
      std::vector<cv::Point2d> pts;
      for (const auto& p : s.at("points")) pts.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
      if (type == "polygon") {
        if (pts.size() < 3)
          throw MaskError(where + ": a polygon needs at least 3 points, got " + std::to_string(pts.size()));
        inst.polygons.push_back(pts);
      } else if (type == "rectangle") {
        if (pts.size() != 2) throw MaskError(where + ": a rectangle needs 2 points");
        inst.polygons.push_back({pts[0], {pts[1].x, pts[0].y}, pts[1], {pts[0].x, pts[1].y}});
      } else if (type == "mask") {
        if (pts.size() != 2 || !s.contains("mask") || !s["mask"].is_string())
          throw MaskError(where + ": a mask shape needs 2 points and a base64 mask");
        const auto bytes = base64Decode(s["mask"].get<std::string>(), where);
        cv::Mat crop = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
        if (crop.empty()) throw MaskError(where + ": the mask is not a readable PNG");
        const int x0 = static_cast<int>(std::lround(pts[0].x)), y0 = static_cast<int>(std::lround(pts[0].y));
        inst.pixels = cv::Mat::zeros(out.height, out.width, CV_8U);
        const cv::Rect dst = cv::Rect(x0, y0, crop.cols, crop.rows) & cv::Rect(0, 0, out.width, out.height);
        if (dst.area() > 0) {
          const cv::Mat inside = crop(cv::Rect(dst.x - x0, dst.y - y0, dst.width, dst.height)) > 0;
          cv::Mat target = inst.pixels(dst);
          inside.copyTo(target);
        }
      } else {
        throw MaskError(where + ": shape_type '" + type + "' is not a region (expected polygon, rectangle or mask)");
      }
      out.instances.push_back(std::move(inst));
    }
    return out;
  });
}

std::string base64Encode(const std::vector<std::uint8_t>& b) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((b.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < b.size(); i += 3) {
    const unsigned v = (b[i] << 16) | ((i + 1 < b.size() ? b[i + 1] : 0) << 8) | (i + 2 < b.size() ? b[i + 2] : 0);
    o += t[(v >> 18) & 63];
    o += t[(v >> 12) & 63];
    o += i + 1 < b.size() ? t[(v >> 6) & 63] : '=';
    o += i + 2 < b.size() ? t[v & 63] : '=';
  }
  return o;
}

std::string labelmeJson(const std::vector<MaskInstance>& instances, int width, int height, const std::string& imagePath) {
  json j;
  j["version"] = "5.2.1";
  j["flags"] = json::object();
  j["imagePath"] = imagePath;
  j["imageData"] = nullptr;
  j["imageWidth"] = width;
  j["imageHeight"] = height;
  j["shapes"] = json::array();
  for (const auto& inst : instances) {
    const cv::Mat bits = rasterize({inst}, width, height);
    const cv::Mat inside = bits > 0;
    if (cv::countNonZero(inside) == 0) continue;
    const cv::Rect box = cv::boundingRect(inside);
    std::vector<std::uint8_t> png;
    cv::imencode(".png", inside(box), png);
    j["shapes"].push_back({{"label", std::string(kClassNames[inst.cls])},
                           {"shape_type", "mask"},
                           {"points", {{box.x, box.y}, {box.x + box.width - 1, box.y + box.height - 1}}},
                           {"mask", base64Encode(png)},
                           {"group_id", nullptr},
                           {"description", inst.confidence < 1 ? "confidence " + std::to_string(inst.confidence) : ""},
                           {"flags", json::object()}});
  }
  return j.dump(1);
}

}  // namespace dm::detect
