#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <filesystem>
#include <random>
#include <sstream>

#include "io/colmap_model.h"
#include "io/format_error.h"

using namespace dm;
using Catch::Approx;

namespace {

io::ColmapModel sample() {
  io::ColmapModel m;
  geom::Camera c;
  c.width = 640;
  c.height = 480;
  c.fx = 500;
  c.fy = 502;
  c.cx = 319.25;
  c.cy = 239.75;
  c.dist = {0.1, -0.02, 0.001, -0.002, 0.003, 0, 0, 0};
  m.cameras[3] = io::fromCamera(c);
  m.cameras[7] = {"SIMPLE_RADIAL", 1280, 720, {900, 640.5, 360.5, -0.05}};
  for (std::uint32_t id : {2u, 5u}) {
    io::ColmapImage im;
    im.pose.R = Eigen::AngleAxisd(0.3 * id, Eigen::Vector3d(0.2, 1, 0.1).normalized()).toRotationMatrix();
    im.pose.t = Eigen::Vector3d(10.0 * id, -3, 400);
    im.camera = id == 2 ? 3 : 7;
    im.name = "frame_" + std::to_string(id) + ".png";
    im.points2D = {{12.25, 30.5, 100}, {50, 60, -1}, {-0.5, 479.5, 101}};
    m.images[id] = im;
  }
  m.points[100] = {1.5, -2.25, 800, 10, 20, 30, 0.5, {{2, 0}, {5, 0}}};
  m.points[101] = {-1, 2, 900.125, 255, 0, 7, 1.25, {{2, 2}, {5, 2}}};
  return m;
}

void same(const io::ColmapModel& a, const io::ColmapModel& b) {
  REQUIRE(a.cameras.size() == b.cameras.size());
  for (const auto& [id, c] : a.cameras) {
    CHECK(b.cameras.at(id).model == c.model);
    CHECK(b.cameras.at(id).params == c.params);
  }
  REQUIRE(a.images.size() == b.images.size());
  for (const auto& [id, im] : a.images) {
    const auto& o = b.images.at(id);
    CHECK((o.pose.R - im.pose.R).norm() < 1e-12);
    CHECK((o.pose.t - im.pose.t).norm() < 1e-12);
    CHECK(o.name == im.name);
    REQUIRE(o.points2D.size() == im.points2D.size());
    for (std::size_t k = 0; k < im.points2D.size(); ++k) {
      CHECK(o.points2D[k].x == Approx(im.points2D[k].x).margin(1e-12));
      CHECK(o.points2D[k].point3D == im.points2D[k].point3D);
    }
  }
  REQUIRE(a.points.size() == b.points.size());
  for (const auto& [id, p] : a.points) {
    CHECK(b.points.at(id).z == p.z);
    CHECK(b.points.at(id).track.size() == p.track.size());
  }
}

std::string bytesOf(void (*w)(std::ostream&, const io::ColmapModel&), const io::ColmapModel& m) {
  std::ostringstream s;
  w(s, m);
  return s.str();
}

}  // namespace

TEST_CASE("COLMAP models round-trip through text and binary folders", "[io][colmap]") {
  const auto m = sample();
  io::validate(m, "sample");
  const auto dir = std::filesystem::temp_directory_path() / "dm_colmap_rt";
  std::filesystem::remove_all(dir);
  io::writeColmapModel(m, dir / "txt", io::ColmapFormat::Text);
  io::writeColmapModel(m, dir / "bin", io::ColmapFormat::Binary);
  same(m, io::readColmapModel(dir / "txt"));
  same(m, io::readColmapModel(dir / "bin"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("COLMAP pixel origin is converted at the boundary", "[io][colmap]") {
  std::istringstream cams("1 PINHOLE 640 480 500 500 320 240\n");
  io::ColmapModel m;
  io::readCamerasText(cams, "cameras.txt", m);
  const auto c = io::toCamera(m.cameras.at(1), "cameras.txt");
  CHECK(c.cx == 319.5);
  CHECK(c.cy == 239.5);
  std::istringstream ims("# c\n1 1 0 0 0 0 0 0 1 a.png\n10.5 20.5 -1\n");
  io::readImagesText(ims, "images.txt", m);
  CHECK(m.images.at(1).points2D[0].x == 10.0);
  CHECK(m.images.at(1).points2D[0].y == 20.0);
  // Written back with the +0.5.
  const std::string text = bytesOf(io::writeImagesText, m);
  CHECK(text.find("10.5 20.5 -1") != std::string::npos);
}

TEST_CASE("COLMAP text readers name the file and line of bad input", "[io][colmap]") {
  auto err = [](auto reader, const std::string& text) {
    io::ColmapModel m;
    std::istringstream in(text);
    try {
      reader(in, "x.txt", m);
    } catch (const io::FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(err(io::readCamerasText, "1 PINHOLE 640 480 500 500 320\n").find("x.txt: line 1: PINHOLE takes 4") == 0);
  CHECK(err(io::readCamerasText, "1 NOPE 640 480 1\n").find("unknown camera model") != std::string::npos);
  CHECK(err(io::readCamerasText, "1 PINHOLE 640 480 5 5 3 3\n1 PINHOLE 640 480 5 5 3 3\n").find("line 2: duplicate CAMERA_ID") !=
        std::string::npos);
  CHECK(err(io::readImagesText, "1 1 0 0 0 0 0 0 1 a.png\n").find("no POINTS2D line") != std::string::npos);
  CHECK(err(io::readImagesText, "1 2 0 0 0 0 0 0 1 a.png\n\n").find("not unit length") != std::string::npos);
  CHECK(err(io::readImagesText, "1 1 0 0 0 0 0 0 1 a.png\n1 2\n").find("line 2: POINTS2D needs triples") != std::string::npos);
  CHECK(err(io::readPointsText, "1 0 0 0 1 2 3 0.5 1\n").find("TRACK needs pairs") != std::string::npos);
  CHECK(err(io::readPointsText, "1 0 0 nan 1 2 3 0.5\n").find("expected a finite number") != std::string::npos);
  CHECK(err(io::readRigsText, "1 2 CAMERA 1 CAMERA 2 1 1 0 0\n").find("missing") != std::string::npos);
  CHECK(err(io::readFramesText, "1 1 1 0 0 0 0 0 0 2 CAMERA 1 1\n").find("NUM_DATA_IDS 2") != std::string::npos);

  // Cross-references.
  auto m = sample();
  m.images.at(2).camera = 99;
  CHECK_THROWS_AS(io::validate(m, "model"), io::FormatError);
  m = sample();
  m.points.at(100).track.push_back({5, 1});  // image 5 point2D 1 observes nothing
  CHECK_THROWS_AS(io::validate(m, "model"), io::FormatError);
  m = sample();
  m.images.at(5).points2D[1].point3D = 555;
  CHECK_THROWS_AS(io::validate(m, "model"), io::FormatError);
}

TEST_CASE("COLMAP rigs and frames of the newer text layout are read, checked and kept", "[io][colmap]") {
  io::ColmapModel m;
  std::istringstream rigs(
      "# Rig calib list\n1 2 CAMERA 1 CAMERA 2 1 -0.99997 -0.00111 -0.00753 0.00129 -0.193 0.00085 0.0070\n2 1 CAMERA 3\n");
  io::readRigsText(rigs, "rigs.txt", m);
  std::istringstream frames("1 1 0.998 0.041 0.0419 -0.0231 -5.26 -0.17 0.12 2 CAMERA 1 1 CAMERA 2 2\n");
  io::readFramesText(frames, "frames.txt", m);
  CHECK(m.rigs.size() == 2);
  CHECK(m.frames.size() == 1);
  std::istringstream frame3("1 3 1 0 0 0 0 0 0 1 CAMERA 1 1\n");
  io::ColmapModel m2 = m;
  m2.frames.clear();
  CHECK_THROWS_AS(io::readFramesText(frame3, "frames.txt", m2), io::FormatError);  // rig 3 does not exist
}

TEST_CASE("COLMAP binary readers reject every truncation and survive random bytes", "[io][colmap][fuzz]") {
  const auto m = sample();
  using W = void (*)(std::ostream&, const io::ColmapModel&);
  using R = void (*)(std::istream&, const std::string&, io::ColmapModel&);
  const std::vector<std::pair<W, R>> pairs = {{io::writeCamerasBinary, io::readCamerasBinary},
                                              {io::writeImagesBinary, io::readImagesBinary},
                                              {io::writePointsBinary, io::readPointsBinary}};
  std::mt19937_64 rng(17);
  for (const auto& [w, r] : pairs) {
    const std::string full = bytesOf(w, m);
    for (std::size_t n = 0; n < full.size(); ++n) {  // every prefix is an error naming an offset
      io::ColmapModel out;
      std::istringstream in(full.substr(0, n));
      try {
        r(in, "f.bin", out);
        FAIL("truncated to " << n << " bytes was accepted");
      } catch (const io::FormatError& e) {
        CHECK(std::string(e.what()).find("f.bin: offset ") == 0);
      }
    }
    for (int trial = 0; trial < 400; ++trial) {  // flipped bytes and random garbage: an error or a model
      std::string s = full;
      for (int k = 0; k < 1 + trial % 4; ++k) s[rng() % s.size()] = static_cast<char>(rng());
      if (trial % 5 == 0) {
        s.resize(rng() % 200);
        for (char& ch : s) ch = static_cast<char>(rng());
      }
      io::ColmapModel out;
      std::istringstream in(s);
      try {
        r(in, "f.bin", out);
      } catch (const io::FormatError&) {
      }
    }
  }
  // The same for the text readers.
  for (int trial = 0; trial < 600; ++trial) {
    std::string s = bytesOf(trial % 3 == 0 ? io::writeCamerasText : trial % 3 == 1 ? io::writeImagesText : io::writePointsText, m);
    for (int k = 0; k < 1 + trial % 5; ++k) s[rng() % s.size()] = " 0-.e#\n9x"[rng() % 9];
    io::ColmapModel out;
    std::istringstream in(s);
    try {
      (trial % 3 == 0 ? io::readCamerasText : trial % 3 == 1 ? io::readImagesText : io::readPointsText)(in, "f.txt", out);
    } catch (const io::FormatError&) {
    }
  }
}

TEST_CASE("COLMAP camera models convert to the OpenCV model or are refused", "[io][colmap]") {
  io::ColmapCamera full{"FULL_OPENCV", 100, 80, {50, 51, 50.5, 40.5, 0.1, 0.2, 0.01, 0.02, 0.3, 0.4, 0.5, 0.6}};
  const auto c = io::toCamera(full, "c");
  CHECK(c.cx == 50);
  CHECK(c.dist[7] == 0.6);
  CHECK(io::fromCamera(c).params == full.params);
  io::ColmapCamera fish{"OPENCV_FISHEYE", 100, 80, {50, 51, 50, 40, 0.1, 0.2, 0.3, 0.4}};
  CHECK_THROWS_AS(io::toCamera(fish, "c"), io::FormatError);
}
