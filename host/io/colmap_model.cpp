#include "colmap_model.h"

#include <Eigen/Geometry>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <iterator>
#include <set>
#include <sstream>

#include "atomic_write.h"
#include "format_error.h"

namespace dm::io {

namespace fs = std::filesystem;

namespace {

struct ModelInfo {
  int id;
  const char* name;
  int params;
};
constexpr std::array<ModelInfo, 11> kModels = {{{0, "SIMPLE_PINHOLE", 3},
                                                {1, "PINHOLE", 4},
                                                {2, "SIMPLE_RADIAL", 4},
                                                {3, "RADIAL", 5},
                                                {4, "OPENCV", 8},
                                                {5, "OPENCV_FISHEYE", 8},
                                                {6, "FULL_OPENCV", 12},
                                                {7, "FOV", 5},
                                                {8, "SIMPLE_RADIAL_FISHEYE", 4},
                                                {9, "RADIAL_FISHEYE", 5},
                                                {10, "THIN_PRISM_FISHEYE", 12}}};

std::string lineAt(std::size_t n) { return "line " + std::to_string(n); }

// Whitespace-separated tokens of one text line, parsed strictly.
class Tokens {
 public:
  Tokens(const std::string& line, const std::string& source, std::size_t lineNo)
      : source_(source), where_(lineAt(lineNo)) {
    std::istringstream s(line);
    std::string t;
    while (s >> t) tokens_.push_back(t);
  }
  std::size_t size() const { return tokens_.size(); }
  std::size_t left() const { return tokens_.size() - pos_; }
  const std::string& next(const char* what) {
    if (pos_ >= tokens_.size()) throw formatError(source_, where_, std::string("missing ") + what);
    return tokens_[pos_++];
  }
  template <class T>
  T integer(const char* what) {
    const std::string& t = next(what);
    T v{};
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size())
      throw formatError(source_, where_, std::string("expected an integer ") + what + ", got '" + t + "'");
    return v;
  }
  double real(const char* what) {
    const std::string& t = next(what);
    double v = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(v))
      throw formatError(source_, where_, std::string("expected a finite number ") + what + ", got '" + t + "'");
    return v;
  }
  void end() const {
    if (pos_ != tokens_.size())
      throw formatError(source_, where_, "unexpected extra value '" + tokens_[pos_] + "'");
  }
  FormatError error(const std::string& what) const { return formatError(source_, where_, what); }

 private:
  std::vector<std::string> tokens_;
  std::size_t pos_ = 0;
  std::string source_, where_;
};

bool dataLine(const std::string& line) {
  for (char c : line) {
    if (c == '#') return false;
    if (!std::isspace(static_cast<unsigned char>(c))) return true;
  }
  return false;
}

geom::Pose poseFrom(const std::array<double, 4>& q, const Eigen::Vector3d& t, const Tokens& tok) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::abs(n - 1) < 1e-3)) throw tok.error("quaternion is not unit length (norm " + std::to_string(n) + ")");
  Eigen::Quaterniond qq(q[0] / n, q[1] / n, q[2] / n, q[3] / n);
  return {qq.toRotationMatrix(), t};
}

std::array<double, 4> quatOf(const geom::Pose& p) {
  Eigen::Quaterniond q(p.R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  return {q.w(), q.x(), q.y(), q.z()};
}

std::string num(double v) {
  char b[32];
  auto [p, ec] = std::to_chars(b, b + sizeof b, v);  // shortest round-trip representation
  return std::string(b, p);
}

// Binary reading from memory with the byte offset in every error.
class Bytes {
 public:
  Bytes(std::istream& in, const std::string& source)
      : data_(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()), source_(source) {}
  template <class T>
  T get(const char* what) {
    if (data_.size() - pos_ < sizeof(T))
      throw formatError(source_, "offset " + std::to_string(pos_),
                        std::string("truncated: expected ") + what + " (" + std::to_string(sizeof(T)) + " bytes)");
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  double real(const char* what) {
    const std::size_t at = pos_;
    const double v = get<double>(what);
    if (!std::isfinite(v)) throw error(at, std::string("non-finite ") + what);
    return v;
  }
  // A count whose records need at least `minBytes` each: rejected when the rest of the file cannot hold them.
  std::uint64_t count(const char* what, std::size_t minBytes) {
    const std::size_t at = pos_;
    const auto n = get<std::uint64_t>(what);
    if (minBytes > 0 && n > (data_.size() - pos_) / minBytes)
      throw error(at, std::string(what) + " " + std::to_string(n) + " exceeds what the remaining " +
                          std::to_string(data_.size() - pos_) + " bytes can hold");
    return n;
  }
  std::string cstring(const char* what) {
    const auto end = data_.find('\0', pos_);
    if (end == std::string::npos) throw error(pos_, std::string("truncated: unterminated ") + what);
    std::string s = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  void end() const {
    if (pos_ != data_.size())
      throw error(pos_, std::to_string(data_.size() - pos_) + " unexpected trailing bytes");
  }
  std::size_t offset() const { return pos_; }
  FormatError error(std::size_t at, const std::string& what) const {
    return formatError(source_, "offset " + std::to_string(at), what);
  }

 private:
  std::string data_;
  std::size_t pos_ = 0;
  std::string source_;
};

template <class T>
void put(std::ostream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof v);
}

void checkCameraFields(const ColmapCamera& c, const std::function<FormatError(const std::string&)>& err) {
  const auto n = colmapModelParams(c.model);
  if (!n) throw err("unknown camera model '" + c.model + "'");
  if (static_cast<int>(c.params.size()) != *n)
    throw err(c.model + " takes " + std::to_string(*n) + " parameters, got " + std::to_string(c.params.size()));
  if (c.width <= 0 || c.height <= 0 || c.width > 100000 || c.height > 100000)
    throw err("image size " + std::to_string(c.width) + "x" + std::to_string(c.height) + " is out of range");
}

}  // namespace

std::optional<int> colmapModelParams(const std::string& model) {
  for (const auto& m : kModels)
    if (model == m.name) return m.params;
  return std::nullopt;
}
std::optional<std::string> colmapModelName(int id) {
  for (const auto& m : kModels)
    if (m.id == id) return std::string(m.name);
  return std::nullopt;
}
std::optional<int> colmapModelId(const std::string& model) {
  for (const auto& m : kModels)
    if (model == m.name) return m.id;
  return std::nullopt;
}

geom::Camera toCamera(const ColmapCamera& c, const std::string& source) {
  geom::Camera g;
  g.width = c.width;
  g.height = c.height;
  const auto& p = c.params;
  const auto need = colmapModelParams(c.model);
  if (!need || static_cast<int>(p.size()) != *need)
    throw formatError(source, "", "camera model '" + c.model + "' with " + std::to_string(p.size()) + " parameters");
  if (c.model == "SIMPLE_PINHOLE" || c.model == "SIMPLE_RADIAL" || c.model == "RADIAL") {
    g.fx = g.fy = p[0];
    g.cx = p[1];
    g.cy = p[2];
    if (c.model != "SIMPLE_PINHOLE") g.dist[0] = p[3];
    if (c.model == "RADIAL") g.dist[1] = p[4];
  } else if (c.model == "PINHOLE" || c.model == "OPENCV" || c.model == "FULL_OPENCV") {
    g.fx = p[0];
    g.fy = p[1];
    g.cx = p[2];
    g.cy = p[3];
    for (std::size_t i = 4; i < p.size(); ++i) g.dist[i - 4] = p[i];
  } else {
    throw formatError(source, "", "camera model " + c.model + " is not a pinhole + OpenCV distortion model");
  }
  g.cx -= 0.5;  // COLMAP: corner of the top-left pixel; OpenCV: its centre
  g.cy -= 0.5;
  g.check(source);
  return g;
}

ColmapCamera fromCamera(const geom::Camera& c) {
  ColmapCamera out{"FULL_OPENCV", c.width, c.height, {c.fx, c.fy, c.cx + 0.5, c.cy + 0.5}};
  for (double d : c.dist) out.params.push_back(d);
  return out;
}

// ---- text ----

void readCamerasText(std::istream& in, const std::string& source, ColmapModel& m) {
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (!dataLine(line)) continue;
    Tokens t(line, source, n);
    const auto id = t.integer<std::uint32_t>("CAMERA_ID");
    ColmapCamera c;
    c.model = t.next("MODEL");
    c.width = t.integer<int>("WIDTH");
    c.height = t.integer<int>("HEIGHT");
    while (t.left()) c.params.push_back(t.real("camera parameter"));
    checkCameraFields(c, [&](const std::string& w) { return t.error(w); });
    if (!m.cameras.emplace(id, std::move(c)).second) throw t.error("duplicate CAMERA_ID " + std::to_string(id));
  }
}

void readImagesText(std::istream& in, const std::string& source, ColmapModel& m) {
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!dataLine(line)) continue;
    Tokens t(line, source, n);
    const auto id = t.integer<std::uint32_t>("IMAGE_ID");
    std::array<double, 4> q;
    for (double& v : q) v = t.real("quaternion");
    Eigen::Vector3d tr;
    for (int i = 0; i < 3; ++i) tr[i] = t.real("translation");
    ColmapImage im;
    im.pose = poseFrom(q, tr, t);
    im.camera = t.integer<std::uint32_t>("CAMERA_ID");
    im.name = t.next("NAME");
    while (t.left()) im.name += " " + t.next("NAME");  // names may contain spaces
    // The POINTS2D line follows (it may be empty, but it must exist).
    if (!std::getline(in, line)) throw t.error("image " + std::to_string(id) + " has no POINTS2D line");
    ++n;
    Tokens p(line, source, n);
    if (p.size() % 3 != 0) throw p.error("POINTS2D needs triples (X, Y, POINT3D_ID), got " + std::to_string(p.size()) + " values");
    while (p.left()) {
      Observation o;
      o.x = p.real("X") - 0.5;
      o.y = p.real("Y") - 0.5;
      o.point3D = p.integer<std::int64_t>("POINT3D_ID");
      if (o.point3D < -1) throw p.error("POINT3D_ID " + std::to_string(o.point3D) + " is negative");
      im.points2D.push_back(o);
    }
    if (!m.images.emplace(id, std::move(im)).second) throw t.error("duplicate IMAGE_ID " + std::to_string(id));
  }
}

void readPointsText(std::istream& in, const std::string& source, ColmapModel& m) {
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (!dataLine(line)) continue;
    Tokens t(line, source, n);
    const auto id = t.integer<std::uint64_t>("POINT3D_ID");
    ColmapPoint p;
    p.x = t.real("X");
    p.y = t.real("Y");
    p.z = t.real("Z");
    const int r = t.integer<int>("R"), g = t.integer<int>("G"), b = t.integer<int>("B");
    if (r < 0 || r > 255 || g < 0 || g > 255 || b < 0 || b > 255) throw t.error("colour outside 0..255");
    p.r = static_cast<std::uint8_t>(r);
    p.g = static_cast<std::uint8_t>(g);
    p.b = static_cast<std::uint8_t>(b);
    p.error = t.real("ERROR");
    if (t.left() % 2 != 0) throw t.error("TRACK needs pairs (IMAGE_ID, POINT2D_IDX)");
    while (t.left()) {
      TrackElement e;
      e.image = t.integer<std::uint32_t>("track IMAGE_ID");
      e.point2D = t.integer<std::uint32_t>("track POINT2D_IDX");
      p.track.push_back(e);
    }
    if (!m.points.emplace(id, std::move(p)).second) throw t.error("duplicate POINT3D_ID " + std::to_string(id));
  }
}

namespace {
// SENSOR_TYPE SENSOR_ID [HAS_POSE [7 numbers]] groups, checked for shape.
void checkSensorType(Tokens& t) {
  const std::string& type = t.next("SENSOR_TYPE");
  if (type != "CAMERA" && type != "IMU") throw t.error("unknown SENSOR_TYPE '" + type + "'");
}
}  // namespace

void readRigsText(std::istream& in, const std::string& source, ColmapModel& m) {
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (!dataLine(line)) continue;
    Tokens t(line, source, n);
    const auto id = t.integer<std::uint32_t>("RIG_ID");
    const auto sensors = t.integer<std::uint32_t>("NUM_SENSORS");
    if (sensors == 0) throw t.error("a rig needs at least its reference sensor");
    checkSensorType(t);
    t.integer<std::uint32_t>("REF_SENSOR_ID");
    for (std::uint32_t s = 1; s < sensors; ++s) {
      checkSensorType(t);
      t.integer<std::uint32_t>("SENSOR_ID");
      const int hasPose = t.integer<int>("HAS_POSE");
      if (hasPose != 0 && hasPose != 1) throw t.error("HAS_POSE must be 0 or 1");
      if (hasPose) {
        std::array<double, 4> q;
        for (double& v : q) v = t.real("sensor_from_rig quaternion");
        Eigen::Vector3d tr;
        for (int i = 0; i < 3; ++i) tr[i] = t.real("sensor_from_rig translation");
        poseFrom(q, tr, t);
      }
    }
    t.end();
    ColmapRig rig{line.substr(line.find_first_of(" \t") + 1)};
    if (!m.rigs.emplace(id, rig).second) throw t.error("duplicate RIG_ID " + std::to_string(id));
  }
}

void readFramesText(std::istream& in, const std::string& source, ColmapModel& m) {
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (!dataLine(line)) continue;
    Tokens t(line, source, n);
    const auto id = t.integer<std::uint32_t>("FRAME_ID");
    const auto rig = t.integer<std::uint32_t>("RIG_ID");
    if (!m.rigs.empty() && !m.rigs.count(rig)) throw t.error("RIG_ID " + std::to_string(rig) + " is not in rigs.txt");
    std::array<double, 4> q;
    for (double& v : q) v = t.real("rig_from_world quaternion");
    Eigen::Vector3d tr;
    for (int i = 0; i < 3; ++i) tr[i] = t.real("rig_from_world translation");
    poseFrom(q, tr, t);
    const auto count = t.integer<std::uint32_t>("NUM_DATA_IDS");
    if (t.left() != 3ull * count) throw t.error("NUM_DATA_IDS " + std::to_string(count) + " disagrees with the triples that follow");
    for (std::uint32_t k = 0; k < count; ++k) {
      checkSensorType(t);
      t.integer<std::uint32_t>("SENSOR_ID");
      t.integer<std::uint64_t>("DATA_ID");
    }
    ColmapFrame f{line.substr(line.find_first_of(" \t") + 1)};
    if (!m.frames.emplace(id, f).second) throw t.error("duplicate FRAME_ID " + std::to_string(id));
  }
}

void writeCamerasText(std::ostream& out, const ColmapModel& m) {
  out << "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      << "# Number of cameras: " << m.cameras.size() << "\n";
  for (const auto& [id, c] : m.cameras) {
    out << id << ' ' << c.model << ' ' << c.width << ' ' << c.height;
    for (double p : c.params) out << ' ' << num(p);
    out << '\n';
  }
}

void writeImagesText(std::ostream& out, const ColmapModel& m) {
  std::size_t obs = 0;
  for (const auto& [id, im] : m.images) obs += im.points2D.size();
  out << "# Image list with two lines of data per image:\n#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
      << "#   POINTS2D[] as (X, Y, POINT3D_ID)\n# Number of images: " << m.images.size()
      << ", mean observations per image: " << (m.images.empty() ? 0.0 : double(obs) / m.images.size()) << "\n";
  for (const auto& [id, im] : m.images) {
    const auto q = quatOf(im.pose);
    out << id;
    for (double v : q) out << ' ' << num(v);
    for (int i = 0; i < 3; ++i) out << ' ' << num(im.pose.t[i]);
    out << ' ' << im.camera << ' ' << im.name << '\n';
    for (std::size_t k = 0; k < im.points2D.size(); ++k) {
      const auto& o = im.points2D[k];
      out << (k ? " " : "") << num(o.x + 0.5) << ' ' << num(o.y + 0.5) << ' ' << o.point3D;
    }
    out << '\n';
  }
}

void writePointsText(std::ostream& out, const ColmapModel& m) {
  std::size_t track = 0;
  for (const auto& [id, p] : m.points) track += p.track.size();
  out << "# 3D point list with one line of data per point:\n"
      << "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n# Number of points: "
      << m.points.size() << ", mean track length: " << (m.points.empty() ? 0.0 : double(track) / m.points.size())
      << "\n";
  for (const auto& [id, p] : m.points) {
    out << id << ' ' << num(p.x) << ' ' << num(p.y) << ' ' << num(p.z) << ' ' << int(p.r) << ' ' << int(p.g) << ' '
        << int(p.b) << ' ' << num(p.error);
    for (const auto& e : p.track) out << ' ' << e.image << ' ' << e.point2D;
    out << '\n';
  }
}

// ---- binary ----

void readCamerasBinary(std::istream& in, const std::string& source, ColmapModel& m) {
  Bytes b(in, source);
  const auto n = b.count("number of cameras", 24);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::size_t at = b.offset();
    const auto id = b.get<std::uint32_t>("CAMERA_ID");
    const auto modelId = b.get<std::int32_t>("MODEL_ID");
    const auto name = colmapModelName(modelId);
    if (!name) throw b.error(at, "unknown camera MODEL_ID " + std::to_string(modelId));
    ColmapCamera c;
    c.model = *name;
    const auto w = b.get<std::uint64_t>("WIDTH"), h = b.get<std::uint64_t>("HEIGHT");
    if (w > 100000 || h > 100000) throw b.error(at, "image size out of range");
    c.width = static_cast<int>(w);
    c.height = static_cast<int>(h);
    for (int k = 0; k < *colmapModelParams(c.model); ++k) c.params.push_back(b.real("camera parameter"));
    checkCameraFields(c, [&](const std::string& w2) { return b.error(at, w2); });
    if (!m.cameras.emplace(id, std::move(c)).second) throw b.error(at, "duplicate CAMERA_ID " + std::to_string(id));
  }
  b.end();
}

void readImagesBinary(std::istream& in, const std::string& source, ColmapModel& m) {
  Bytes b(in, source);
  const auto n = b.count("number of images", 4 + 56 + 4 + 1 + 8);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::size_t at = b.offset();
    const auto id = b.get<std::uint32_t>("IMAGE_ID");
    std::array<double, 4> q;
    for (double& v : q) v = b.real("quaternion");
    Eigen::Vector3d t;
    for (int k = 0; k < 3; ++k) t[k] = b.real("translation");
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::abs(qn - 1) < 1e-3)) throw b.error(at, "quaternion of image " + std::to_string(id) + " is not unit length");
    ColmapImage im;
    im.pose = {Eigen::Quaterniond(q[0] / qn, q[1] / qn, q[2] / qn, q[3] / qn).toRotationMatrix(), t};
    im.camera = b.get<std::uint32_t>("CAMERA_ID");
    im.name = b.cstring("image name");
    const auto np = b.count("number of 2D points", 24);
    im.points2D.resize(np);
    for (auto& o : im.points2D) {
      o.x = b.real("X") - 0.5;
      o.y = b.real("Y") - 0.5;
      const auto pid = b.get<std::uint64_t>("POINT3D_ID");
      o.point3D = pid == std::numeric_limits<std::uint64_t>::max() ? -1 : static_cast<std::int64_t>(pid);
      if (o.point3D < -1) throw b.error(b.offset() - 8, "POINT3D_ID out of range");
    }
    if (!m.images.emplace(id, std::move(im)).second) throw b.error(at, "duplicate IMAGE_ID " + std::to_string(id));
  }
  b.end();
}

void readPointsBinary(std::istream& in, const std::string& source, ColmapModel& m) {
  Bytes b(in, source);
  const auto n = b.count("number of points", 8 + 24 + 3 + 8 + 8);
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::size_t at = b.offset();
    const auto id = b.get<std::uint64_t>("POINT3D_ID");
    ColmapPoint p;
    p.x = b.real("X");
    p.y = b.real("Y");
    p.z = b.real("Z");
    p.r = b.get<std::uint8_t>("R");
    p.g = b.get<std::uint8_t>("G");
    p.b = b.get<std::uint8_t>("B");
    p.error = b.real("ERROR");
    const auto len = b.count("track length", 8);
    p.track.resize(len);
    for (auto& e : p.track) {
      e.image = b.get<std::uint32_t>("track IMAGE_ID");
      e.point2D = b.get<std::uint32_t>("track POINT2D_IDX");
    }
    if (!m.points.emplace(id, std::move(p)).second) throw b.error(at, "duplicate POINT3D_ID " + std::to_string(id));
  }
  b.end();
}

void writeCamerasBinary(std::ostream& out, const ColmapModel& m) {
  put<std::uint64_t>(out, m.cameras.size());
  for (const auto& [id, c] : m.cameras) {
    put<std::uint32_t>(out, id);
    put<std::int32_t>(out, colmapModelId(c.model).value_or(-1));
    put<std::uint64_t>(out, c.width);
    put<std::uint64_t>(out, c.height);
    for (double p : c.params) put(out, p);
  }
}

void writeImagesBinary(std::ostream& out, const ColmapModel& m) {
  put<std::uint64_t>(out, m.images.size());
  for (const auto& [id, im] : m.images) {
    put<std::uint32_t>(out, id);
    for (double v : quatOf(im.pose)) put(out, v);
    for (int i = 0; i < 3; ++i) put(out, im.pose.t[i]);
    put<std::uint32_t>(out, im.camera);
    out.write(im.name.c_str(), static_cast<std::streamsize>(im.name.size() + 1));
    put<std::uint64_t>(out, im.points2D.size());
    for (const auto& o : im.points2D) {
      put(out, o.x + 0.5);
      put(out, o.y + 0.5);
      put<std::uint64_t>(out, o.point3D < 0 ? std::numeric_limits<std::uint64_t>::max()
                                            : static_cast<std::uint64_t>(o.point3D));
    }
  }
}

void writePointsBinary(std::ostream& out, const ColmapModel& m) {
  put<std::uint64_t>(out, m.points.size());
  for (const auto& [id, p] : m.points) {
    put<std::uint64_t>(out, id);
    put(out, p.x);
    put(out, p.y);
    put(out, p.z);
    put(out, p.r);
    put(out, p.g);
    put(out, p.b);
    put(out, p.error);
    put<std::uint64_t>(out, p.track.size());
    for (const auto& e : p.track) {
      put(out, e.image);
      put(out, e.point2D);
    }
  }
}

void validate(const ColmapModel& m, const std::string& source) {
  for (const auto& [id, im] : m.images) {
    if (!m.cameras.count(im.camera))
      throw formatError(source, "image " + std::to_string(id), "refers to CAMERA_ID " + std::to_string(im.camera) + ", which is not in the model");
    const auto& cam = m.cameras.at(im.camera);
    for (std::size_t k = 0; k < im.points2D.size(); ++k) {
      const auto& o = im.points2D[k];
      if (o.point3D < 0) continue;
      const auto it = m.points.find(static_cast<std::uint64_t>(o.point3D));
      if (it == m.points.end())
        throw formatError(source, "image " + std::to_string(id) + " point2D " + std::to_string(k),
                          "refers to POINT3D_ID " + std::to_string(o.point3D) + ", which is not in the model");
      bool back = false;
      for (const auto& e : it->second.track) back |= e.image == id && e.point2D == k;
      if (!back)
        throw formatError(source, "point " + std::to_string(o.point3D),
                          "its track lacks image " + std::to_string(id) + " point2D " + std::to_string(k) + ", which observes it");
    }
    (void)cam;
  }
  for (const auto& [id, p] : m.points) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
    for (const auto& e : p.track) {
      const auto it = m.images.find(e.image);
      if (it == m.images.end())
        throw formatError(source, "point " + std::to_string(id), "track refers to IMAGE_ID " + std::to_string(e.image) + ", which is not in the model");
      if (e.point2D >= it->second.points2D.size())
        throw formatError(source, "point " + std::to_string(id),
                          "track refers to point2D " + std::to_string(e.point2D) + " of image " + std::to_string(e.image) +
                              ", which has " + std::to_string(it->second.points2D.size()));
      if (it->second.points2D[e.point2D].point3D != static_cast<std::int64_t>(id))
        throw formatError(source, "point " + std::to_string(id),
                          "track element (" + std::to_string(e.image) + ", " + std::to_string(e.point2D) + ") observes another point");
      if (!seen.insert({e.image, e.point2D}).second)
        throw formatError(source, "point " + std::to_string(id), "duplicate track element");
    }
  }
}

ColmapModel readColmapModel(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw FormatError(dir.string() + ": not a folder (expected a COLMAP sparse model)");
  ColmapModel m;
  const bool binary = fs::exists(dir / "cameras.bin");
  using Reader = void (*)(std::istream&, const std::string&, ColmapModel&);
  auto read = [&](const char* name, bool required, Reader reader) {
    const fs::path p = dir / name;
    if (!fs::exists(p)) {
      if (required) throw FormatError(p.string() + ": missing (a COLMAP model needs cameras, images and points3D)");
      return;
    }
    std::ifstream in(p, std::ios::binary);
    if (!in) throw FormatError(p.string() + ": cannot be opened");
    reader(in, p.string(), m);
  };
  if (binary) {
    read("cameras.bin", true, readCamerasBinary);
    read("images.bin", true, readImagesBinary);
    read("points3D.bin", true, readPointsBinary);
  } else {
    read("rigs.txt", false, readRigsText);
    read("cameras.txt", true, readCamerasText);
    read("frames.txt", false, readFramesText);
    read("images.txt", true, readImagesText);
    read("points3D.txt", true, readPointsText);
  }
  validate(m, dir.string());
  return m;
}

void writeColmapModel(const ColmapModel& m, const fs::path& dir, ColmapFormat format) {
  fs::create_directories(dir);
  if (format == ColmapFormat::Binary) {
    writeAtomic(dir / "cameras.bin", [&](std::ostream& o) { writeCamerasBinary(o, m); });
    writeAtomic(dir / "images.bin", [&](std::ostream& o) { writeImagesBinary(o, m); });
    writeAtomic(dir / "points3D.bin", [&](std::ostream& o) { writePointsBinary(o, m); });
    return;
  }
  writeAtomic(dir / "cameras.txt", [&](std::ostream& o) { writeCamerasText(o, m); });
  writeAtomic(dir / "images.txt", [&](std::ostream& o) { writeImagesText(o, m); });
  writeAtomic(dir / "points3D.txt", [&](std::ostream& o) { writePointsText(o, m); });
  if (!m.rigs.empty())
    writeAtomic(dir / "rigs.txt", [&](std::ostream& o) {
      o << "# Rig calib list with one line of data per calib:\n# Number of rigs: " << m.rigs.size() << "\n";
      for (const auto& [id, r] : m.rigs) o << id << ' ' << r.line << '\n';
    });
  if (!m.frames.empty())
    writeAtomic(dir / "frames.txt", [&](std::ostream& o) {
      o << "# Frame list with one line of data per frame:\n# Number of frames: " << m.frames.size() << "\n";
      for (const auto& [id, f] : m.frames) o << id << ' ' << f.line << '\n';
    });
}

}  // namespace dm::io
