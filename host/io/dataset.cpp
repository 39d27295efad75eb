#include "dataset.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <spdlog/spdlog.h>

#include "calibration.h"
#include "colmap_model.h"
#include "format_error.h"
#include "json_int.h"
#include "image_file.h"
#include "poses.h"

namespace dm::io {

namespace fs = std::filesystem;
using nlohmann::json;

bool Dataset::hasPoses() const {
  return std::any_of(frames.begin(), frames.end(), [](const Frame& f) { return f.pose.has_value(); });
}

namespace {

struct Ctx {
  fs::path root;
  std::string source;
  FormatError error(const std::string& where, const std::string& what) const { return formatError(source, where, what); }
  fs::path path(const json& j, const std::string& where) const {
    if (!j.is_string() || j.get<std::string>().empty()) throw error(where, "expected a file path");
    const fs::path p = root / j.get<std::string>();
    if (!fs::exists(p)) throw error(where, p.string() + " does not exist");
    return p;
  }
};

void onlyKeys(const json& j, std::initializer_list<const char*> keys, const Ctx& c, const std::string& where) {
  if (!j.is_object()) throw c.error(where, "expected an object");
  for (const auto& [k, v] : j.items())
    if (std::none_of(keys.begin(), keys.end(), [&](const char* x) { return k == x; }))
      throw c.error(where, "unknown key '" + k + "'");
}

double num(const json& j, const char* key, const Ctx& c, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number()) throw c.error(where, std::string("missing number '") + key + "'");
  return j[key].get<double>();
}

// An image side in pixels (a cast of anything else to int is undefined).
int pixels(const json& j, const char* key, const Ctx& c, const std::string& where) {
  num(j, key, c, where);  // present and a number
  const auto v = imageSide(j[key]);
  if (!v) throw c.error(where, std::string("'") + key + "' must be a whole number of pixels from 1 to 65535");
  return *v;
}

std::ifstream openFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw FormatError(p.string() + ": cannot be opened");
  return in;
}

geom::Camera camera(const json& j, const Ctx& c, const std::string& where) {
  if (j.contains("k_file")) {
    onlyKeys(j, {"k_file", "width", "height"}, c, where);
    const fs::path p = c.path(j["k_file"], where + ".k_file");
    auto in = openFile(p);
    return readKFile(in, p.string(), pixels(j, "width", c, where), pixels(j, "height", c, where));
  }
  if (j.contains("open3d")) {
    onlyKeys(j, {"open3d"}, c, where);
    const fs::path p = c.path(j["open3d"], where + ".open3d");
    auto in = openFile(p);
    return readOpen3dIntrinsic(in, p.string());
  }
  onlyKeys(j, {"model", "width", "height", "fx", "fy", "cx", "cy", "distortion"}, c, where);
  if (j.value("model", "opencv") != "opencv") throw c.error(where, "model must be \"opencv\" (pinhole + OpenCV distortion)");
  geom::Camera g;
  g.width = pixels(j, "width", c, where);
  g.height = pixels(j, "height", c, where);
  g.fx = num(j, "fx", c, where);
  g.fy = num(j, "fy", c, where);
  g.cx = num(j, "cx", c, where);
  g.cy = num(j, "cy", c, where);
  if (j.contains("distortion")) {
    const json& d = j["distortion"];
    if (!d.is_array() || d.size() > 8 || (d.size() != 0 && d.size() != 4 && d.size() != 5 && d.size() != 8))
      throw c.error(where, "distortion must list k1 k2 p1 p2 [k3 [k4 k5 k6]]");
    for (std::size_t i = 0; i < d.size(); ++i) {
      if (!d[i].is_number()) throw c.error(where, "distortion must be numbers");
      g.dist[i] = d[i].get<double>();
    }
  }
  g.check(c.source + ": " + where);
  return g;
}

geom::Pose rigid(const json& j, const Ctx& c, const std::string& where) {
  onlyKeys(j, {"rotation", "translation_mm"}, c, where);
  geom::Pose p;
  const json& r = j.at("rotation");
  const json& t = j.at("translation_mm");
  if (!r.is_array() || r.size() != 3 || !t.is_array() || t.size() != 3)
    throw c.error(where, "expected rotation (3 rows of 3) and translation_mm (3)");
  for (int i = 0; i < 3; ++i) {
    if (!r[i].is_array() || r[i].size() != 3) throw c.error(where, "rotation must be 3 rows of 3 numbers");
    for (int k = 0; k < 3; ++k) p.R(i, k) = r[i][k].get<double>();
    p.t[i] = t[i].get<double>();
  }
  if (!((p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-4) || !(p.R.determinant() > 0))
    throw c.error(where, "rotation is not a rotation matrix");
  return p;
}

std::vector<fs::path> glob(const Ctx& c, const std::string& pattern, const std::string& where) {
  const fs::path pat = c.root / pattern;
  const std::string name = pat.filename().string();
  const auto star = name.find('*');
  if (star == std::string::npos || name.find('*', star + 1) != std::string::npos)
    throw c.error(where, "a pattern has one '*' in its file name, e.g. \"rgb/*.png\"");
  const std::string pre = name.substr(0, star), post = name.substr(star + 1);
  if (!fs::is_directory(pat.parent_path())) throw c.error(where, pat.parent_path().string() + " is not a folder");
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(pat.parent_path())) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && n.size() >= pre.size() + post.size() && n.starts_with(pre) && n.ends_with(post))
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw c.error(where, "no file matches " + pat.string());
  return out;
}

void loadFrames(const json& j, const Ctx& c, Dataset& d) {
  if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string where = "frames[" + std::to_string(i) + "]";
      onlyKeys(j[i], {"name", "rgb", "depth", "masks", "label_map", "timestamp", "pose"}, c, where);
      Frame f;
      f.rgb = c.path(j[i].value("rgb", json()), where + ".rgb");
      f.depth = c.path(j[i].value("depth", json()), where + ".depth");
      f.name = j[i].value("name", f.rgb.stem().string());
      if (j[i].contains("masks")) f.masks = c.path(j[i]["masks"], where + ".masks");
      else if (j[i].contains("label_map")) f.masks = c.path(j[i]["label_map"], where + ".label_map");
      if (j[i].contains("timestamp")) f.timestamp = num(j[i], "timestamp", c, where);
      if (j[i].contains("pose")) {
        const fs::path p = c.path(j[i]["pose"], where + ".pose");
        auto in = openFile(p);
        f.pose = readMatrix4CamToWorld(in, p.string());
      }
      d.frames.push_back(std::move(f));
    }
  } else if (j.is_object()) {
    onlyKeys(j, {"rgb", "depth", "masks", "pose"}, c, "frames");
    if (!j.contains("rgb") || !j.contains("depth")) throw c.error("frames", "patterns need \"rgb\" and \"depth\"");
    const auto rgb = glob(c, j["rgb"].get<std::string>(), "frames.rgb");
    const auto depth = glob(c, j["depth"].get<std::string>(), "frames.depth");
    if (rgb.size() != depth.size())
      throw c.error("frames", std::to_string(rgb.size()) + " RGB files but " + std::to_string(depth.size()) + " depth files");
    std::vector<fs::path> masks;
    if (j.contains("masks")) {
      masks = glob(c, j["masks"].get<std::string>(), "frames.masks");
      if (masks.size() != rgb.size())
        throw c.error("frames", std::to_string(rgb.size()) + " RGB files but " + std::to_string(masks.size()) + " mask files");
    }
    // One pose file per frame (a 4x4 camera-to-world matrix, as 7-Scenes' frame-NNNNNN.pose.txt), in the
    // same sorted order as the images.
    std::vector<fs::path> poses;
    if (j.contains("pose")) {
      poses = glob(c, j["pose"].get<std::string>(), "frames.pose");
      if (poses.size() != rgb.size())
        throw c.error("frames", std::to_string(rgb.size()) + " RGB files but " + std::to_string(poses.size()) + " pose files");
    }
    for (std::size_t i = 0; i < rgb.size(); ++i) {
      Frame f;
      f.rgb = rgb[i];
      f.depth = depth[i];
      f.name = rgb[i].stem().string();
      if (!masks.empty()) f.masks = masks[i];
      if (!poses.empty()) {
        auto in = openFile(poses[i]);
        f.pose = readMatrix4CamToWorld(in, poses[i].string());
      }
      d.frames.push_back(std::move(f));
    }
  } else {
    throw c.error("frames", "expected a list of frames or an object of file patterns");
  }
  if (d.frames.empty()) throw c.error("frames", "no frames");
  std::set<std::string> names;
  for (const auto& f : d.frames)
    if (!names.insert(f.name).second) throw c.error("frames", "duplicate frame name '" + f.name + "'");
}

void loadInspection(const json& j, const Ctx& c, InspectionInfo& info) {
  if (!j.is_object()) throw c.error("inspection", "expected an object of texts (structure, element, inspector, ...)");
  onlyKeys(j, {"structure", "element", "inspector", "organisation", "date", "sequence"}, c, "inspection");
  for (auto [key, field] : {std::pair{"structure", &info.structure}, std::pair{"element", &info.element},
                            std::pair{"inspector", &info.inspector}, std::pair{"organisation", &info.organisation},
                            std::pair{"date", &info.date}, std::pair{"sequence", &info.sequence}}) {
    if (!j.contains(key)) continue;
    if (!j[key].is_string()) throw c.error(std::string("inspection.") + key, "expected a text");
    *field = j[key].get<std::string>();
  }
}

void loadPoses(const json& j, const Ctx& c, Dataset& d) {
  onlyKeys(j, {"format", "path"}, c, "poses");
  const std::string format = j.value("format", "");
  const fs::path p = c.path(j.value("path", json()), "poses.path");
  d.posesSource = format + ":" + p.string();
  auto byOrder = [&](const std::vector<geom::Pose>& poses) {
    if (poses.size() != d.frames.size())
      throw FormatError(p.string() + ": " + std::to_string(poses.size()) + " poses for " + std::to_string(d.frames.size()) + " frames");
    for (std::size_t i = 0; i < poses.size(); ++i) d.frames[i].pose = poses[i];
  };
  if (format == "colmap" || format == "colmap_text" || format == "colmap_binary") {
    const auto poses = posesByName(readColmapModel(p), d.frames);
    for (std::size_t i = 0; i < d.frames.size(); ++i)
      if (poses[i]) d.frames[i].pose = poses[i];
  } else if (format == "tum") {
    auto in = openFile(p);
    const auto poses = readTumTrajectory(in, p.string());
    const bool stamped = std::all_of(d.frames.begin(), d.frames.end(), [](const Frame& f) { return f.timestamp.has_value(); });
    if (!stamped) {
      std::vector<geom::Pose> v;
      for (const auto& s : poses) v.push_back(s.pose);
      byOrder(v);
    } else {
      for (auto& f : d.frames) {  // nearest timestamp within 20 ms (TUM's associate.py default)
        double best = 0.02;
        for (const auto& s : poses)
          if (std::abs(s.timestamp - *f.timestamp) <= best) {
            best = std::abs(s.timestamp - *f.timestamp);
            f.pose = s.pose;
          }
      }
    }
  } else if (format == "txyz_qxyzw") {
    auto in = openFile(p);
    byOrder(readTxyzQxyzw(in, p.string()));
  } else if (format == "redwood_log") {
    auto in = openFile(p);
    byOrder(readRedwoodLog(in, p.string()));
  } else {
    throw c.error("poses.format", "unknown '" + format + "' (colmap, tum, txyz_qxyzw, redwood_log; or a \"pose\" file per frame)");
  }
}

}  // namespace

std::vector<std::optional<std::uint32_t>> imagesOfFrames(const ColmapModel& m, const std::vector<Frame>& frames) {
  std::map<std::string, std::uint32_t> byName;
  for (const auto& [id, im] : m.images) byName[im.name] = id;
  std::vector<std::optional<std::uint32_t>> out(frames.size());
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto& f = frames[i];
    for (const std::string& key : {f.rgb.filename().string(), f.name, f.name + f.rgb.extension().string(), f.name + ".png",
                                   f.name + ".jpg"})
      if (const auto it = byName.find(key); it != byName.end()) {
        out[i] = it->second;
        break;
      }
  }
  return out;
}

std::vector<std::optional<geom::Pose>> posesByName(const ColmapModel& m, const std::vector<Frame>& frames) {
  std::vector<std::optional<geom::Pose>> out(frames.size());
  const auto images = imagesOfFrames(m, frames);
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (images[i]) out[i] = m.images.at(*images[i]).pose;
  return out;
}

namespace {

// The cameras and the rig: from a device's calibration file, or from rgb_camera / depth_camera / depth_to_rgb;
// an implausible lens model is a warning.
void loadCameras(const json& j, const Ctx& c, Dataset& d) {
  if (j.contains("calibration")) {
    const json& cal = j["calibration"];
    onlyKeys(cal, {"format", "path", "color_width", "color_height", "depth_width", "depth_height"}, c, "calibration");
    const fs::path p = c.path(cal.value("path", json()), "calibration.path");
    auto cin = openFile(p);
    const std::string format = cal.value("format", "");
    RgbdCalibration k;
    if (format == "azure_kinect" || format == "femto_bolt") {
      auto size = [&](const char* key) { return cal.contains(key) ? pixels(cal, key, c, "calibration") : 0; };
      k = readAzureKinect(cin, p.string(), size("color_width"), size("color_height"), size("depth_width"),
                          size("depth_height"));
    } else if (format == "realsense") {
      k = readRealSense(cin, p.string());
    } else {
      throw c.error("calibration.format", "unknown '" + format + "' (azure_kinect, femto_bolt, realsense)");
    }
    d.rgb = k.rgb;
    d.depthRegistered = !k.depth;
    d.depth = k.depth.value_or(k.rgb);
    d.depthToRgb = k.depthToRgb;
    if (k.depthScaleMm) d.depthScaleMm = *k.depthScaleMm;
  } else {
    if (!j.contains("rgb_camera")) throw c.error("", "needs \"rgb_camera\" or \"calibration\"");
    d.rgb = camera(j["rgb_camera"], c, "rgb_camera");
    if (!j.contains("depth_camera") || j["depth_camera"] == "registered") {
      d.depthRegistered = true;
      d.depth = d.rgb;
    } else {
      d.depth = camera(j["depth_camera"], c, "depth_camera");
    }
    if (j.contains("depth_to_rgb")) d.depthToRgb = rigid(j["depth_to_rgb"], c, "depth_to_rgb");
  }
  for (const auto& [name, cam] : {std::pair<const char*, const geom::Camera&>{"RGB", d.rgb}, {"depth", d.depth}}) {
    const std::string why = cam.implausibility();
    if (!why.empty())
      spdlog::warn("{}: the {} camera's calibration looks implausible: {} (check the distortion coefficients)",
                   c.source, name, why);
  }
}

TransferCurve transferOf(const json& j, const Ctx& c) {
  if (!j.contains("transfer")) return {};
  if (!j["transfer"].is_string()) throw c.error("transfer", "expected \"srgb\", \"linear\" or \"gamma:G\"");
  try {
    return TransferCurve::parse(j["transfer"].get<std::string>());
  } catch (const std::invalid_argument& e) {
    throw c.error("transfer", e.what());
  }
}

}  // namespace

Dataset loadDataset(const fs::path& file) {
  Dataset d;
  d.file = fs::is_directory(file) ? file / "dataset.json" : file;
  d.root = d.file.parent_path();
  const Ctx c{d.root, d.file.string()};
  std::ifstream in(d.file);
  if (!in) throw FormatError(d.file.string() + ": cannot be opened (expected a dataset.json)");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    throw c.error("", std::string("not valid JSON (") + e.what() + ")");
  }
  try {
    onlyKeys(j, {"format", "version", "units", "source", "class_names", "class_aliases", "rgb_camera", "depth_camera",
                 "depth_to_rgb", "depth_scale_mm", "depth_invalid", "calibration", "frames", "poses", "transfer",
                 "inspection"},
             c, "");
    if (j.contains("inspection")) loadInspection(j["inspection"], c, d.inspection);
    if (j.value("format", "defectmap-dataset") != "defectmap-dataset") throw c.error("format", "expected \"defectmap-dataset\"");
    if (j.value("version", 1) != 1) throw c.error("version", "only version 1 is known");
    loadCameras(j, c, d);
    d.transfer = transferOf(j, c);
    if (j.contains("depth_scale_mm")) d.depthScaleMm = num(j, "depth_scale_mm", c, "");
    if (!(d.depthScaleMm > 0 && d.depthScaleMm < 1000)) throw c.error("depth_scale_mm", "must be > 0 (mm per depth unit; TUM: 0.2)");
    if (j.contains("depth_invalid"))
      for (const auto& v : j["depth_invalid"]) {
        if (!v.is_number_unsigned() || v.get<unsigned>() > 65535) throw c.error("depth_invalid", "expected values 1..65535");
        d.depthInvalid.push_back(static_cast<std::uint16_t>(v.get<unsigned>()));
      }
    if (j.contains("class_names")) d.modelClassNames = j["class_names"].get<std::vector<std::string>>();
    if (j.contains("class_aliases")) d.classAliases = j["class_aliases"].get<std::map<std::string, std::string>>();
    if (!j.contains("frames")) throw c.error("", "needs \"frames\"");
    loadFrames(j["frames"], c, d);
    if (j.contains("poses")) loadPoses(j["poses"], c, d);
  } catch (const json::exception& e) {
    throw c.error("", std::string("unexpected value (") + e.what() + ")");
  }
  return d;
}

std::vector<std::uint16_t> readDepth(const Dataset& d, const Frame& f) {
  return depthFromImage(d, f, readImage(f.depth, cv::IMREAD_UNCHANGED));
}

std::vector<std::uint16_t> decodeDepth(const Dataset& d, const Frame& f, const std::vector<unsigned char>& bytes) {
  return depthFromImage(d, f, decodeImage(bytes, cv::IMREAD_UNCHANGED, f.depth));
}

std::vector<std::uint16_t> depthFromImage(const Dataset& d, const Frame& f, const cv::Mat& m) {
  if (m.empty()) throw FormatError(f.depth.string() + ": cannot be read as an image (missing or corrupt)");
  if (m.type() != CV_16UC1) throw FormatError(f.depth.string() + ": depth must be a 16-bit single-channel image");
  if (m.cols != d.depth.width || m.rows != d.depth.height)
    throw FormatError(f.depth.string() + ": depth is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                      ", the depth camera is " + std::to_string(d.depth.width) + "x" + std::to_string(d.depth.height));
  std::vector<std::uint16_t> out(m.total());
  for (int y = 0; y < m.rows; ++y) std::copy(m.ptr<std::uint16_t>(y), m.ptr<std::uint16_t>(y) + m.cols, out.begin() + std::size_t(y) * m.cols);
  if (!d.depthInvalid.empty())
    for (auto& v : out)
      if (std::find(d.depthInvalid.begin(), d.depthInvalid.end(), v) != d.depthInvalid.end()) v = 0;
  return out;
}

}  // namespace dm::io
