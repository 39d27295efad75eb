// The classical detector, measured on real data: CrackForest's 118 road images (../shared/data), pixel F1 with a
// 2-px tolerance. It need not be good; the figure is reported and held from getting worse.
#include "detect/classical.h"

#include <catch2/catch_test_macros.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

using namespace dm::detect;
namespace fs = std::filesystem;

TEST_CASE("the classical detector finds a synthetic dark crack and a bright blob", "[detect][classical]") {
  cv::Mat img(240, 320, CV_8UC3, cv::Scalar(140, 140, 140));
  cv::randn(img, cv::Scalar(140, 140, 140), cv::Scalar(6, 6, 6));
  cv::line(img, {20, 200}, {300, 40}, cv::Scalar(60, 60, 60), 2);
  cv::circle(img, {80, 60}, 25, cv::Scalar(235, 235, 235), cv::FILLED);
  const auto found = detectClassical(img);
  cv::Mat truth = cv::Mat::zeros(img.size(), CV_8U);
  cv::line(truth, {20, 200}, {300, 40}, 255, 2);
  const MaskInstance* crack = nullptr;
  const MaskInstance* bright = nullptr;
  for (const auto& m : found) (m.cls == 0 ? crack : bright) = &m;
  REQUIRE(crack);
  REQUIRE(bright);
  const PixelScore s = scorePixels(crack->pixels, truth, 2);
  CHECK(s.f1() > 0.8);
  CHECK(bright->pixels.at<std::uint8_t>(60, 80) == 255);
}

TEST_CASE("scorePixels counts within the tolerance", "[detect][classical]") {
  cv::Mat truth = cv::Mat::zeros(20, 20, CV_8U), pred = cv::Mat::zeros(20, 20, CV_8U);
  truth.col(10).setTo(255);
  pred.col(12).setTo(255);  // 2 px away: all correct at tolerance 2, none at 1
  CHECK(scorePixels(pred, truth, 2).f1() == 1.0);
  CHECK(scorePixels(pred, truth, 1).f1() == 0.0);
  CHECK(scorePixels(cv::Mat::zeros(20, 20, CV_8U), truth, 2).recall() == 0.0);
}

TEST_CASE("CrackForest: pixel F1 of the classical detector at a 2-px tolerance", "[detect][classical][data]") {
  const fs::path root = fs::path(DEFECTMAP_SHARED_DATA) / "crack-crackforest";
  if (!fs::exists(root / "image")) SKIP("no CrackForest data at " << root.string());
  // The defaults were chosen on images 001-040 (a sweep of threshold, elongation and size); 041-118 are held out.
  PixelScore total, heldOut;
  int images = 0;
  for (const auto& e : fs::directory_iterator(root / "image")) {
    const cv::Mat img = cv::imread(e.path().string());
    const cv::Mat truth =
        cv::imread((root / "mask" / (e.path().stem().string() + ".png")).string(), cv::IMREAD_GRAYSCALE);
    REQUIRE(!img.empty());
    REQUIRE(!truth.empty());
    cv::Mat pred = cv::Mat::zeros(img.size(), CV_8U);
    for (const auto& m : detectClassical(img))
      if (m.cls == 0) pred = m.pixels;
    const PixelScore s = scorePixels(pred, truth > 0, 2);
    total.add(s);
    if (std::stoi(e.path().stem().string()) > 40) heldOut.add(s);
    ++images;
  }
  CHECK(images == 118);
  WARN("CrackForest, classical detector, 2-px tolerance: all "
       << images << " images P " << total.precision() << " R " << total.recall() << " F1 " << total.f1()
       << "; held-out 041-118 P " << heldOut.precision() << " R " << heldOut.recall() << " F1 " << heldOut.f1());
  CHECK(heldOut.f1() > 0.5);  // measured when written: see the WARN line and the README
}
