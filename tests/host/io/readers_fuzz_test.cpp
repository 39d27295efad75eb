// Every reader of user files, fed seeded mutations of a valid file (truncated, characters replaced, numbers
// swapped for extreme ones): it returns or throws one error whose one-line message names the file. A crash,
// a hang, an allocation blow-up or a raw library exception fails the test. A few seconds per reader.
#include <catch2/catch_test_macros.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "detect/frame_masks.h"
#include "detect/masks.h"
#include "eval/ground_truth.h"
#include "io/calibration.h"
#include "io/dataset.h"
#include "io/poses.h"
#include "report/ply.h"
#include "run/config.h"
#include "support/calibration_samples.h"
#include "support/ci_dataset.h"

using namespace dm;
namespace fs = std::filesystem;

namespace {

const char* kExtremes[] = {"1e308", "-1e308", "1e30", "-1", "0", "nan", "inf", "-0", "4294967296", "99999999999", "\"x\"", "[]", "{}", "null"};

std::string mutate(const std::string& good, std::mt19937& rng) {
  std::string s = good;
  switch (rng() % 4) {
    case 0:  // truncated
      s.resize(rng() % (s.size() + 1));
      break;
    case 1:  // characters replaced
      for (int k = 0, n = 1 + rng() % 4; k < n && !s.empty(); ++k) s[rng() % s.size()] = static_cast<char>(32 + rng() % 95);
      break;
    case 2: {  // a number replaced by an extreme value
      std::vector<std::size_t> starts;
      for (std::size_t i = 0; i < s.size(); ++i)
        if (std::isdigit(static_cast<unsigned char>(s[i])) && (i == 0 || (!std::isalnum(static_cast<unsigned char>(s[i - 1])) && s[i - 1] != '.')))
          starts.push_back(i);
      if (starts.empty()) break;
      const std::size_t a = starts[rng() % starts.size()];
      std::size_t b = a;
      while (b < s.size() && (std::isalnum(static_cast<unsigned char>(s[b])) || s[b] == '.' || s[b] == '-' || s[b] == '+')) ++b;
      s.replace(a, b - a, kExtremes[rng() % std::size(kExtremes)]);
      break;
    }
    default: {  // a line duplicated or dropped
      std::vector<std::string> lines;
      std::istringstream in(s);
      for (std::string l; std::getline(in, l);) lines.push_back(l);
      if (lines.empty()) break;
      const std::size_t k = rng() % lines.size();
      if (rng() % 2) lines.insert(lines.begin() + k, lines[k]);
      else lines.erase(lines.begin() + k);
      s.clear();
      for (const auto& l : lines) s += l + "\n";
    }
  }
  return s;
}

// Runs `read` on `n` mutations of `good`; every failure must be one line naming `source`.
void fuzz(const std::string& what, const std::string& good, const std::string& source, int n, std::uint32_t seed,
          const std::function<void(const std::string&)>& read) {
  std::mt19937 rng(seed);
  int failures = 0;
  for (int k = 0; k < n; ++k) {
    const std::string s = k == 0 ? good : mutate(good, rng);
    try {
      read(s);
    } catch (const std::exception& e) {
      ++failures;
      const std::string m = e.what();
      if (m.find(source) == std::string::npos || m.find('\n') != std::string::npos)
        FAIL(what << ": mutation " << k << " gave an error that does not name " << source << " on one line: '" << m
                  << "'\ninput:\n" << s.substr(0, 2000));
    }
  }
  INFO(what << ": " << failures << " of " << n << " mutations refused");
  CHECK(failures > 0);  // the mutations do reach the checks
}

void writeText(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary | std::ios::trunc) << s; }

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "fuzz" / name;
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("fuzz: pose files (TUM, quaternion lines, 4x4 matrices, Redwood logs)", "[io][fuzz]") {
  fuzz("tum", "# timestamp tx ty tz qx qy qz qw\n1305031102.175304 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n"
              "1305031102.211214 1.3303 0.6256 1.6464 0.6579 0.6161 -0.2932 -0.3189\n", "gt.txt", 1500, 1,
       [](const std::string& s) { std::istringstream in(s); io::readTumTrajectory(in, "gt.txt"); });
  fuzz("txyz", "1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\n0.1 0.2 0.3 0 0 0 1\n", "p.txt", 1500, 2,
       [](const std::string& s) { std::istringstream in(s); io::readTxyzQxyzw(in, "p.txt"); });
  fuzz("matrix", "0 -1 0 0.5\n1 0 0 0\n0 0 1 0\n0 0 0 1\n", "pose.txt", 1500, 3,
       [](const std::string& s) { std::istringstream in(s); io::readMatrix4CamToWorld(in, "pose.txt"); });
  fuzz("redwood", "0 0 1\n1 0 0 0\n0 1 0 0\n0 0 1 2\n0 0 0 1\n1 1 2\n1 0 0 0.1\n0 1 0 0\n0 0 1 2\n0 0 0 1\n", "t.log", 1500, 4,
       [](const std::string& s) { std::istringstream in(s); io::readRedwoodLog(in, "t.log"); });
}

TEST_CASE("fuzz: calibration importers (K files, Open3D, Azure Kinect / Femto Bolt, RealSense)", "[io][fuzz]") {
  fuzz("kfile", "585 0 320\n0 585 240\n0 0 1\n0.1 -0.2 0 0 0.01\n", "K.txt", 1500, 5,
       [](const std::string& s) { std::istringstream in(s); io::readKFile(in, "K.txt", 640, 480).check("K.txt"); });
  fuzz("open3d", R"({"width": 640, "height": 480, "intrinsic_matrix": [585, 0, 0, 0, 585, 0, 320, 240, 1]})", "cam.json", 1500, 6,
       [](const std::string& s) { std::istringstream in(s); io::readOpen3dIntrinsic(in, "cam.json"); });
  fuzz("azure", test::kAzureKinectCalibration,
       "femto.json", 1500, 7, [](const std::string& s) { std::istringstream in(s); io::readAzureKinect(in, "femto.json"); });
  fuzz("realsense", test::kRealSenseCalibration,
       "rs.json", 1500, 8, [](const std::string& s) { std::istringstream in(s); io::readRealSense(in, "rs.json"); });
}

TEST_CASE("fuzz: dataset.json, the config file and eval's inputs", "[io][fuzz]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  const std::string dataset = test::slurp(d.datasetJson);
  const fs::path bad = d.root / "fuzz-dataset.json";
  fuzz("dataset.json", dataset, "fuzz-dataset.json", 300, 9, [&](const std::string& s) {
    writeText(bad, s);
    io::loadDataset(bad);
  });
  fs::remove(bad);

  const fs::path dir = scratch("config");
  const std::string yaml = "device: ref\nvote:\n  tau1: 0.5\n  min_views: 3\n  frame_batch: 8\ncluster:\n  eps_mm: 7.5\n"
                           "  min_pts: 5\nquantify:\n  width_views: 12\n  standards: [EN1992-1-1:X0-XC1]\noutputs:\n  ifc: true\n";
  fuzz("config", yaml, "c.yaml", 800, 10, [&](const std::string& s) {
    writeText(dir / "c.yaml", s);
    run::RunConfig c;
    run::applyConfigFile(dir / "c.yaml", c);
    c.check();
  });

  const std::string gt = test::slurp(d.gtJson);
  fuzz("gt.json", gt, "fuzz-gt.json", 120, 11, [&](const std::string& s) {
    writeText(dir / "fuzz-gt.json", s);
    eval::readGroundTruth(dir / "fuzz-gt.json");
  });

  // points.ply: a small labelled cloud, its bytes mutated.
  report::LabelledCloud cloud;
  for (int i = 0; i < 50; ++i) {
    cloud.points.push_back({float(i), float(2 * i), 600.0f});
    cloud.rgb.push_back({10, 20, 30});
    cloud.cls.push_back(i % 3 - 1);
    cloud.instance.push_back(i % 4 - 1);
  }
  report::writePly(dir / "good.ply", cloud);
  const std::string ply = test::slurp(dir / "good.ply");
  fuzz("points.ply", ply, "fuzz.ply", 800, 12, [&](const std::string& s) {
    writeText(dir / "fuzz.ply", s);
    report::readPly(dir / "fuzz.ply");
  });
}

TEST_CASE("fuzz: PNG label maps, as bytes and as odd images", "[detect][fuzz]") {
  const fs::path dir = scratch("labels");
  cv::Mat labels(36, 64, CV_8U, cv::Scalar(0));
  labels(cv::Rect(5, 5, 20, 4)).setTo(1);
  labels(cv::Rect(30, 10, 12, 12)).setTo(3);
  labels(cv::Rect(50, 20, 6, 6)).setTo(255);
  std::vector<unsigned char> png;
  cv::imencode(".png", labels, png);
  const std::string good(png.begin(), png.end());
  fuzz("label map bytes", good, "m.png", 800, 13, [&](const std::string& s) {
    writeText(dir / "m.png", s);
    detect::readFrameMasks(dir / "m.png", 64, 36, detect::ClassMap::identity());
  });
  // Decoded maps of other depths, channels and values.
  std::mt19937 rng(14);
  for (int k = 0; k < 300; ++k) {
    const int type = std::vector<int>{CV_8U, CV_16U, CV_8UC3, CV_32F, CV_16S}[rng() % 5];
    cv::Mat m(1 + rng() % 40, 1 + rng() % 40, type);
    cv::randu(m, 0, std::vector<double>{12, 300, 40000}[rng() % 3]);
    try {
      detect::labelMapInstances(m, "odd.png", detect::ClassMap::identity());
    } catch (const std::exception& e) {
      const std::string msg = e.what();
      if (msg.find("odd.png") == std::string::npos || msg.find('\n') != std::string::npos)
        FAIL("label map of type " << type << ": '" << msg << "'");
    }
  }
}
