#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/calibration.h"
#include "io/dataset.h"
#include "io/format_error.h"
#include "io/poses.h"
#include "support/calibration_samples.h"
#include "synth/synth.h"

using namespace dm;
using Catch::Approx;
namespace fs = std::filesystem;

namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const io::FormatError& e) {
    return e.what();
  }
  return "no error";
}

void write(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << s;
}

}  // namespace

TEST_CASE("plain K files, with and without distortion", "[io][calibration]") {
  std::istringstream k("585 0 320\n0 585 240\n0 0 1\n");
  const auto c = io::readKFile(k, "K.txt", 640, 480);
  CHECK(c.fx == 585);
  CHECK(c.cy == 240);
  std::istringstream kd("500 0 320 0 501 240 0 0 1  0.1 -0.2 0.001 0.002 0.03");
  CHECK(io::readKFile(kd, "K.txt", 640, 480).dist[4] == 0.03);
  std::istringstream skew("500 2 320 0 501 240 0 0 1");
  CHECK(errorOf([&] { io::readKFile(skew, "K.txt", 640, 480); }).find("K.txt: K must be") == 0);
  std::istringstream shortK("500 0 320 0 501");
  CHECK(errorOf([&] { io::readKFile(shortK, "K.txt", 640, 480); }).find("got 5 numbers") != std::string::npos);
}

TEST_CASE("calibration image sizes are whole pixel counts in range, never an overflowing cast", "[io][calibration]") {
  // Found by the fuzz loop under UBSan: a width of 2^32 was cast to int.
  for (const char* w : {"4294967296", "0", "-3", "640.5", "1e30"}) {
    std::istringstream in(std::string(R"({"width": )") + w + R"(, "height": 480, "intrinsic_matrix": [585, 0, 0, 0, 585, 0, 320, 240, 1]})");
    CHECK(errorOf([&] { io::readOpen3dIntrinsic(in, "cam.json"); }) == "cam.json: 'width' must be a whole number of pixels from 1 to 65535");
  }
  const fs::path dir = fs::temp_directory_path() / "dm_dataset_sides";
  fs::create_directories(dir);
  write(dir / "dataset.json", R"({"rgb_camera": {"width": 1e11, "height": 480, "fx": 500, "fy": 500, "cx": 320, "cy": 240},
    "frames": []})");
  CHECK(errorOf([&] { io::loadDataset(dir / "dataset.json"); }).find("'width' must be a whole number of pixels") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("Azure Kinect / Femto Bolt calibration: p2 is stored before p1", "[io][calibration]") {
  // The SDK struct form (pixels, OpenCV centre origin), depth_to_color in mm.
  std::istringstream s(test::kAzureKinectCalibration);
  const auto k = io::readAzureKinect(s, "femto.json");
  CHECK(k.rgb.dist[2] == -0.0003);  // OpenCV p1
  CHECK(k.rgb.dist[3] == 0.0007);   // OpenCV p2
  CHECK(k.rgb.dist[4] == 0.01);     // k3
  CHECK(k.depth->dist[7] == 0.87);
  CHECK(k.depthToRgb.t.x() == -32.1);

  // The raw device JSON: normalized, corner origin, metres.
  std::istringstream raw(R"({"CalibrationInformation": {"Cameras": [
    {"Location": "CALIBRATION_CameraLocationD0", "SensorWidth": 1024, "SensorHeight": 1024,
     "Intrinsics": {"ModelParameters": [0.5, 0.5, 0.49, 0.49, 1,2,3,4,5,6, 0,0, 0.0002, 0.0001, 1.7]},
     "Rt": {"Rotation": [1,0,0,0,1,0,0,0,1], "Translation": [0,0,0]}},
    {"Location": "CALIBRATION_CameraLocationPV0", "SensorWidth": 4096, "SensorHeight": 3072,
     "Intrinsics": {"ModelParameters": [0.5, 0.5, 0.47, 0.627, 0.1,0.2,0.3,0,0,0, 0,0, 0.002, 0.001, 1.7]},
     "Rt": {"Rotation": [1,0,0,0,1,0,0,0,1], "Translation": [-0.032, 0.002, 0.004]}}]}})");
  const auto r = io::readAzureKinect(raw, "raw.json", 2048, 1536);
  CHECK(r.rgb.width == 2048);
  CHECK(r.rgb.cx == Approx(1023.5));
  CHECK(r.rgb.fx == Approx(0.47 * 2048));
  CHECK(r.rgb.dist[2] == 0.001);
  CHECK(r.rgb.dist[3] == 0.002);
  CHECK(r.depthToRgb.t.x() == Approx(-32));
  std::istringstream raw2(raw.str());
  CHECK(errorOf([&] { io::readAzureKinect(raw2, "raw.json", 1920, 1080); }).find("another aspect ratio") != std::string::npos);
}

TEST_CASE("RealSense intrinsics: column-major extrinsics in metres, depth scale", "[io][calibration]") {
  std::istringstream s(test::kRealSenseCalibration);

  const auto k = io::readRealSense(s, "rs.json");
  CHECK(k.rgb.dist[4] == 0.05);
  CHECK(*k.depthScaleMm == Approx(1.0));
  CHECK(k.depthToRgb.t.x() == Approx(15));
  CHECK(k.depthToRgb.R(0, 1) == Approx(-0.1411));  // column-major: the second value is R(1,0)
}

TEST_CASE("pose files: TUM, quaternion lines, 4x4 matrices and Redwood logs are camera->world in metres",
          "[io][poses]") {
  std::istringstream tum("# ts tx ty tz qx qy qz qw\n1.0 1 2 3 0 0 0 1\n");
  const auto t = io::readTumTrajectory(tum, "gt.txt");
  REQUIRE(t.size() == 1);
  CHECK((t[0].pose.center() - Eigen::Vector3d(1000, 2000, 3000)).norm() < 1e-9);
  std::istringstream bad("1.0 1 2 3 0 0 0\n");
  CHECK(errorOf([&] { io::readTumTrajectory(bad, "gt.txt"); }).find("gt.txt: line 1: expected 8 values") == 0);
  std::istringstream m4("0 -1 0 0.5\n1 0 0 0\n0 0 1 0\n0 0 0 1\n");
  const auto p = io::readMatrix4CamToWorld(m4, "pose.txt");
  CHECK((p.center() - Eigen::Vector3d(500, 0, 0)).norm() < 1e-9);
  CHECK((p.R * Eigen::Vector3d(0, 1, 0) - Eigen::Vector3d(1, 0, 0)).norm() < 1e-12);  // world y -> camera x
  std::istringstream log("0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 2\n0 0 0 1\n1 1 2\n1 0 0 0\n0 1 0 0\n0 0 1\n");
  CHECK(errorOf([&] { io::readRedwoodLog(log, "t.log"); }).find("expected 4 numbers") != std::string::npos);
}

TEST_CASE("the synthetic dataset loads with its known poses", "[io][dataset][synth]") {
  const fs::path dir = fs::temp_directory_path() / "dm_dataset_ci";
  fs::remove_all(dir);
  synth::SynthOptions o;
  o.preset = "ci";
  o.rgbWidth = 320;
  o.rgbHeight = 180;
  o.depthWidth = 128;
  o.depthHeight = 128;
  o.rgbSamples = 1;
  synth::generateDataset(synth::withPresetDefaults(o), dir, {});
  const auto d = io::loadDataset(dir / "dataset.json");
  REQUIRE(d.frames.size() == 18);
  CHECK(d.hasPoses());
  CHECK(d.rgb.width == 320);
  CHECK(d.depth.width == 128);
  CHECK(!d.depthRegistered);
  const auto depth = io::readDepth(d, d.frames[3]);
  CHECK(depth.size() == 128u * 128u);
  for (const auto& f : d.frames) CHECK(f.pose.has_value());

  // Bad descriptions name the file and the problem.
  auto j = nlohmann::json::parse(std::ifstream(dir / "dataset.json"));
  j["colour_camera"] = 1;
  write(dir / "bad1.json", j.dump());
  CHECK(errorOf([&] { io::loadDataset(dir / "bad1.json"); }).find("bad1.json: unknown key 'colour_camera'") != std::string::npos);
  j.erase("colour_camera");
  j["frames"][2]["depth"] = "depth/missing.png";
  write(dir / "bad2.json", j.dump());
  CHECK(errorOf([&] { io::loadDataset(dir / "bad2.json"); }).find("frames[2].depth") != std::string::npos);
  j["frames"][2]["depth"] = "depth/000002.png";
  // The images' transfer curve: sRGB unless stated; a bad one is named.
  CHECK(j.contains("transfer"));  // the generator states the curve it drew
  j.erase("transfer");
  write(dir / "srgb.json", j.dump());
  CHECK(io::loadDataset(dir / "srgb.json").transfer.kind == TransferCurve::Srgb);
  j["transfer"] = "gamma:1.9";
  write(dir / "gamma.json", j.dump());
  CHECK(io::loadDataset(dir / "gamma.json").transfer.gamma == Approx(1.9));
  j["transfer"] = "log";
  write(dir / "bad3.json", j.dump());
  const auto e3 = errorOf([&] { io::loadDataset(dir / "bad3.json"); });
  CHECK(e3.find("bad3.json") != std::string::npos);
  CHECK(e3.find("transfer") != std::string::npos);
  CHECK(e3.find("'log'") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("real RGB-D data loads: 7-Scenes kitchen with per-frame camera->world matrices", "[io][dataset][real]") {
  const fs::path data = fs::path(DEFECTMAP_SHARED_DATA) / "rgbd-7scenes-kitchen";
  if (!fs::exists(data)) SKIP("shared data not found at " << data);
  const fs::path dir = fs::temp_directory_path() / "dm_dataset_7s";
  fs::create_directories(dir);
  nlohmann::json j;
  j["rgb_camera"] = {{"k_file", (data / "camera-intrinsics.txt").string()}, {"width", 640}, {"height", 480}};
  j["depth_camera"] = "registered";
  j["depth_invalid"] = {65535};
  for (int i = 0; i < 30; i += 10) {
    char n[32];
    std::snprintf(n, sizeof n, "frame-%06d", i * 10);
    j["frames"].push_back({{"rgb", (data / (std::string(n) + ".color.jpg")).string()},
                           {"depth", (data / (std::string(n) + ".depth.png")).string()},
                           {"pose", (data / (std::string(n) + ".pose.txt")).string()}});
  }
  write(dir / "dataset.json", j.dump());
  const auto d = io::loadDataset(dir / "dataset.json");
  CHECK(d.frames.size() == 3);
  CHECK(d.depthRegistered);
  CHECK(d.rgb.fx == 585);
  // Frame 0's camera centre is the translation column of its camera->world matrix (metres -> mm).
  CHECK((d.frames[0].pose->center() - Eigen::Vector3d(-340.45634, 16.469818, 296.56917)).norm() < 1e-3);
  CHECK(io::readDepth(d, d.frames[0]).size() == 640u * 480u);
  fs::remove_all(dir);
}

TEST_CASE("frame patterns carry per-frame pose files (7-Scenes without listing every frame)", "[io][dataset][real]") {
  const fs::path data = fs::path(DEFECTMAP_SHARED_DATA) / "rgbd-7scenes-kitchen";
  if (!fs::exists(data)) SKIP("shared data not found at " << data);
  const fs::path dir = fs::temp_directory_path() / "dm_dataset_7s_pattern";
  fs::create_directories(dir);
  nlohmann::json j;
  j["rgb_camera"] = {{"k_file", (data / "camera-intrinsics.txt").string()}, {"width", 640}, {"height", 480}};
  j["depth_camera"] = "registered";
  j["frames"] = {{"rgb", (data / "frame-*.color.jpg").string()},
                 {"depth", (data / "frame-*.depth.png").string()},
                 {"pose", (data / "frame-*.pose.txt").string()}};
  write(dir / "dataset.json", j.dump());
  const auto d = io::loadDataset(dir / "dataset.json");
  REQUIRE(d.frames.size() >= 3);
  CHECK(d.hasPoses());
  // Each frame got its own file's pose: the same as reading that file directly.
  for (std::size_t i : {std::size_t{0}, d.frames.size() / 2, d.frames.size() - 1}) {
    const std::string stem = d.frames[i].rgb.filename().string().substr(0, 12);  // frame-NNNNNN
    std::ifstream in(data / (stem + ".pose.txt"));
    const geom::Pose p = io::readMatrix4CamToWorld(in, stem);
    INFO(stem);
    CHECK((d.frames[i].pose->center() - p.center()).norm() < 1e-9);
  }
  // A pose file short: named.
  const fs::path few = dir / "poses";
  fs::create_directories(few);
  fs::copy_file(data / "frame-000000.pose.txt", few / "frame-000000.pose.txt", fs::copy_options::overwrite_existing);
  j["frames"]["pose"] = (few / "frame-*.pose.txt").string();
  write(dir / "dataset.json", j.dump());
  CHECK_THROWS_WITH(io::loadDataset(dir / "dataset.json"), Catch::Matchers::ContainsSubstring("pose files"));
  fs::remove_all(dir);
}

TEST_CASE("dataset.json's inspection block: texts for the report, checked", "[io][dataset]") {
  const fs::path dir = fs::temp_directory_path() / "dm_dataset_inspection";
  fs::create_directories(dir);
  for (const char* f : {"a.png", "a_depth.png"}) std::ofstream(dir / f) << "x";
  nlohmann::json j;
  j["rgb_camera"] = {{"fx", 500.0}, {"fy", 500.0}, {"cx", 319.5}, {"cy", 239.5}, {"width", 640}, {"height", 480}};
  j["depth_camera"] = "registered";
  j["frames"] = {{{"rgb", "a.png"}, {"depth", "a_depth.png"}}};
  j["inspection"] = {{"structure", "Bridge A12"}, {"element", "abutment 2, east face"}, {"inspector", "A. Engineer"},
                     {"date", "2026-11-30"}};
  write(dir / "dataset.json", j.dump());
  const auto d = io::loadDataset(dir / "dataset.json");
  CHECK(d.inspection.structure == "Bridge A12");
  CHECK(d.inspection.element == "abutment 2, east face");
  CHECK(d.inspection.inspector == "A. Engineer");
  CHECK(d.inspection.date == "2026-11-30");
  CHECK(d.inspection.sequence.empty());
  j["inspection"]["weather"] = "rain";
  write(dir / "dataset.json", j.dump());
  CHECK_THROWS_WITH(io::loadDataset(dir / "dataset.json"), Catch::Matchers::ContainsSubstring("inspection"));
  j["inspection"].erase("weather");
  j["inspection"]["date"] = 20261130;
  write(dir / "dataset.json", j.dump());
  CHECK_THROWS_WITH(io::loadDataset(dir / "dataset.json"), Catch::Matchers::ContainsSubstring("inspection.date: expected a text"));
  fs::remove_all(dir);
}

