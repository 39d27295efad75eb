#include "colmap_model.h"

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <fstream>
#include <set>

#include "atomic_write.h"
#include "colmap_internal.h"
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

}  // namespace

namespace detail {

std::array<double, 4> quatOf(const geom::Pose& p) {
  Eigen::Quaterniond q(p.R);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  return {q.w(), q.x(), q.y(), q.z()};
}

void checkCameraFields(const ColmapCamera& c, const std::function<FormatError(const std::string&)>& err) {
  const auto n = colmapModelParams(c.model);
  if (!n) throw err("unknown camera model '" + c.model + "'");
  if (static_cast<int>(c.params.size()) != *n)
    throw err(c.model + " takes " + std::to_string(*n) + " parameters, got " + std::to_string(c.params.size()));
  if (c.width <= 0 || c.height <= 0 || c.width > 100000 || c.height > 100000)
    throw err("image size " + std::to_string(c.width) + "x" + std::to_string(c.height) + " is out of range");
}

}  // namespace detail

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
