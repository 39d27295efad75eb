// COLMAP's binary format (cameras.bin, images.bin, points3D.bin): read from memory, every count checked
// against the bytes left, every error naming the file and the byte offset.
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstring>
#include <iterator>
#include <limits>

#include "colmap_internal.h"
#include "colmap_model.h"
#include "format_error.h"

namespace dm::io {

using detail::checkCameraFields;
using detail::quatOf;

namespace {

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

}  // namespace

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

}  // namespace dm::io
