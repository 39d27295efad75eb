// COLMAP's text format (cameras.txt, images.txt, points3D.txt, rigs.txt, frames.txt): strict token parsing,
// every error naming the file and the line.
#include <Eigen/Geometry>
#include <array>
#include <charconv>
#include <cmath>
#include <sstream>

#include "colmap_internal.h"
#include "colmap_model.h"
#include "format_error.h"

namespace dm::io {

using detail::checkCameraFields;
using detail::quatOf;

namespace {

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

std::string num(double v) {
  char b[32];
  auto [p, ec] = std::to_chars(b, b + sizeof b, v);  // shortest round-trip representation
  return std::string(b, p);
}

}  // namespace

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

}  // namespace dm::io
