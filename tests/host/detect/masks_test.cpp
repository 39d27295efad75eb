// Mask import: YOLO-seg text and label maps into class-bitmask rasters, with the errors users get for bad files.
#include "detect/masks.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "synth/detector.h"

using namespace dm::detect;
using Catch::Matchers::ContainsSubstring;

namespace {
std::vector<MaskInstance> yolo(const std::string& text, const YoloOptions& o = {}) {
  std::istringstream in(text);
  return readYoloSeg(in, "frame.txt", 200, 100, ClassMap::identity(), o);
}
}  // namespace

TEST_CASE("YOLO-seg: training labels and predict output with confidence (and a track id)", "[detect][yolo]") {
  const auto labels = yolo("0 0.1 0.1 0.5 0.1 0.5 0.5\n\n2 0.6 0.6 0.9 0.6 0.9 0.9 0.6 0.9\n");
  REQUIRE(labels.size() == 2);
  CHECK(labels[0].cls == 0);
  CHECK(labels[0].confidence == 1.0);
  CHECK(labels[0].polygons[0][1] == cv::Point2d(100, 10));  // x * width, y * height
  CHECK(labels[1].polygons[0].size() == 4);
  const auto pred = yolo("8 0.1 0.1 0.5 0.1 0.5 0.5 0.87\n");
  REQUIRE(pred.size() == 1);
  CHECK(pred[0].cls == 8);
  CHECK(pred[0].confidence == 0.87);
  YoloOptions track;
  track.layout = YoloLayout::PredictTrack;
  const auto tracked = yolo("3 0.1 0.1 0.5 0.1 0.5 0.5 0.6 17\n", track);
  REQUIRE(tracked.size() == 1);
  CHECK(tracked[0].confidence == 0.6);
  YoloOptions strong;
  strong.minConfidence = 0.9;
  CHECK(yolo("8 0.1 0.1 0.5 0.1 0.5 0.5 0.87\n", strong).empty());
}

TEST_CASE("YOLO-seg: bad input names the file, the line and what was expected", "[detect][yolo]") {
  YoloOptions labelsOnly;
  labelsOnly.layout = YoloLayout::Labels;  // an odd number of coordinates only shows when the layout is known
  CHECK_THROWS_WITH(yolo("0 0.1 0.1 0.5 0.2 0.3\n", labelsOnly),
                    ContainsSubstring("frame.txt:1") && ContainsSubstring("x y pairs"));
  CHECK_THROWS_WITH(yolo("0 0.1 0.1 0.5 0.1\n"), ContainsSubstring("at least 3 points"));
  CHECK_THROWS_WITH(yolo("0 0.1 0.1 0.5 0.1 0.5 0.5\n0 0.1 0.1 1.5 0.1 0.5 0.5\n"),
                    ContainsSubstring("frame.txt:2") && ContainsSubstring("outside the normalized range"));
  CHECK_THROWS_WITH(yolo("9 0.1 0.1 0.5 0.1 0.5 0.5\n"), ContainsSubstring("class id 9 is not mapped"));
  CHECK_THROWS_WITH(yolo("0 0.1 0.1 0.5 0.1 x 0.5\n"), ContainsSubstring("'x' is not a number"));
  CHECK_THROWS_WITH(yolo("1.5 0.1 0.1 0.5 0.1 0.5 0.5\n"), ContainsSubstring("class id '1.5' is not a non-negative integer"));
  // The class token is the one quoted, not the line's last (it once said "class id 0.9" for -1).
  CHECK_THROWS_WITH(yolo("-1 0.1 0.1 0.5 0.1 0.5 0.5 0.9\n"), ContainsSubstring("class id '-1' is not a non-negative integer"));
  CHECK_THROWS_WITH(yolo("1e30 0.1 0.1 0.5 0.1 0.5 0.5\n"), ContainsSubstring("class id '1e30' is out of range"));
  CHECK_THROWS_WITH(yolo("0 0.1 0.1 0.5 0.1 0.5 0.5 1.7\n"), ContainsSubstring("confidence"));
  CHECK(yolo("0 -0.005 0.1 0.5 0.1 0.5 1.004\n").size() == 1);  // within the tolerance: clamped
}

TEST_CASE("YOLO-seg readers never crash on truncated or random bytes", "[detect][yolo][fuzz]") {
  std::mt19937 rng(9);
  const std::string good = "0 0.1 0.1 0.5 0.1 0.5 0.5 0.9\n4 0.2 0.2 0.3 0.2 0.3 0.3 0.2 0.3 0.5\n";
  for (int k = 0; k < 2000; ++k) {
    std::string s = good.substr(0, rng() % (good.size() + 1));
    if (k % 2)
      for (int j = 0; j < 5; ++j)
        if (!s.empty()) s[rng() % s.size()] = static_cast<char>(rng() % 256);
    try {
      yolo(s);
    } catch (const MaskError&) {
    }
  }
  SUCCEED("2000 mangled inputs: results or MaskError, nothing else");
}

TEST_CASE("rasterize: fillPoly's pixels, both bits where masks of two classes overlap, reduced scale",
          "[detect][raster]") {
  MaskInstance a, b;
  a.cls = 0;
  a.polygons = {{{10, 10}, {60, 10}, {60, 40}, {10, 40}}};
  b.cls = 2;
  b.polygons = {{{40, 20}, {90, 20}, {90, 60}, {40, 60}}};
  const cv::Mat r = rasterize({a, b}, 100, 80);
  CHECK(r.at<std::uint16_t>(25, 20) == 0x1);
  CHECK(r.at<std::uint16_t>(30, 50) == 0x5);  // both
  CHECK(r.at<std::uint16_t>(50, 80) == 0x4);
  CHECK(r.at<std::uint16_t>(70, 5) == 0);
  // The same pixels as drawing the polygon with OpenCV directly.
  cv::Mat direct = cv::Mat::zeros(80, 100, CV_8U);
  cv::fillPoly(direct, std::vector<std::vector<cv::Point>>{{{10, 10}, {60, 10}, {60, 40}, {10, 40}}}, 255);
  cv::Mat ours = (r & 0x1) > 0;
  CHECK(cv::countNonZero(ours != direct) == 0);
  const cv::Mat half = rasterize({a, b}, 100, 80, 0.5);
  CHECK((half.cols == 50 && half.rows == 40));
  CHECK(half.at<std::uint16_t>(15, 25) == 0x5);
}

TEST_CASE("label maps become raster instances and round-trip through rasterize", "[detect][labelmap]") {
  cv::Mat labels = cv::Mat::zeros(30, 40, CV_8U);
  labels(cv::Rect(2, 3, 10, 5)).setTo(1);     // class 0
  labels(cv::Rect(20, 10, 8, 8)).setTo(9);    // class 8
  labels(cv::Rect(30, 20, 5, 5)).setTo(255);  // ignored
  const auto inst = labelMapInstances(labels, "map.png", ClassMap::identity());
  REQUIRE(inst.size() == 2);
  const cv::Mat r = rasterize(inst, 40, 30);
  CHECK(cv::countNonZero(r == 0x1) == 50);
  CHECK(cv::countNonZero(r == 0x100) == 64);
  CHECK(cv::countNonZero(r) == 114);
  labels.at<std::uint8_t>(0, 0) = 12;  // class id 11: not mapped
  CHECK_THROWS_WITH(labelMapInstances(labels, "map.png", ClassMap::identity()),
                    ContainsSubstring("map.png: label value 12"));
}

TEST_CASE("the simulated detector's YOLO output reads back into the same masks", "[detect][yolo][synth]") {
  dm::synth::Detection d;
  d.cls = 6;
  d.confidence = 0.75;
  d.polygons = {{{20.5f, 30.25f}, {120.f, 32.f}, {118.f, 80.f}, {25.f, 77.5f}}};
  const std::string text = dm::synth::toYoloSeg({d}, 200, 100);
  const auto back = yolo(text);
  REQUIRE(back.size() == 1);
  CHECK(back[0].cls == 6);
  CHECK(std::abs(back[0].confidence - 0.75) < 1e-5);
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(std::abs(back[0].polygons[0][k].x - d.polygons[0][k].x) < 1e-3);
    CHECK(std::abs(back[0].polygons[0][k].y - d.polygons[0][k].y) < 1e-3);
  }
}

TEST_CASE("class maps from model names, with aliases", "[detect][classes]") {
  const ClassMap m = ClassMap::fromModelNames({"Crack", "spall", "efflorescence", "graffiti"},
                                              {{"Crack", "crack"}, {"spall", "spalling"}});
  CHECK(m.classOfId(0, "t") == 0);
  CHECK(m.classOfId(1, "t") == 2);
  CHECK(m.classOfId(2, "t") == 8);
  CHECK_THROWS_WITH(m.classOfId(3, "model"), ContainsSubstring("class id 3 is not mapped"));
  CHECK(m.classOfName("spall", "t") == 2);
}

TEST_CASE("per-instance binary masks, with their size and class checked", "[detect][binary]") {
  cv::Mat m = cv::Mat::zeros(30, 40, CV_8U);
  m(cv::Rect(5, 5, 10, 3)).setTo(1);  // any non-zero value is inside
  const MaskInstance inst = binaryMaskInstance(m, 3, 40, 30, "inst_0.png");
  const cv::Mat r = rasterize({inst}, 40, 30);
  CHECK(cv::countNonZero(r == 0x8) == 30);
  CHECK_THROWS_WITH(binaryMaskInstance(m, 3, 41, 30, "inst_0.png"),
                    ContainsSubstring("inst_0.png: mask is 40x30, the image 41x30"));
  CHECK_THROWS_WITH(binaryMaskInstance(m, 9, 40, 30, "inst_0.png"), ContainsSubstring("not one of the nine classes"));
  CHECK_THROWS_AS(binaryMaskInstance(cv::Mat::zeros(30, 40, CV_8UC3), 0, 40, 30, "rgb.png"), MaskError);
}
