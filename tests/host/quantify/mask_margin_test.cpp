// The mask margin: a mask's pixels eroded or dilated by a fraction of a pixel against the analytic areas, the
// offset that gives a pixel count, a mask on the image's border (not an outline there), and the run's margin from
// the checked views (median, spread, too little evidence).
#include "quantify/mask_margin.h"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

using namespace dm;
using Catch::Approx;

namespace {

cv::Mat disc(cv::Size size, cv::Point2d c, double r) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      if (std::hypot(x - c.x, y - c.y) <= r) m.at<uchar>(y, x) = 255;
  return m;
}

}  // namespace

TEST_CASE("a mask eroded and dilated by its margin profile holds the analytic area", "[mask_margin]") {
  const double r = 37.3;
  const cv::Mat m = disc({200, 160}, {101.4, 78.8}, r);
  const quantify::MarginProfile p(m, cv::boundingRect(m));
  REQUIRE(p.pixels() == cv::countNonZero(m));
  CHECK(p.pixelsAt(0) == Approx(p.pixels()).epsilon(1e-9));
  double last = p.pixelsAt(-12);
  for (double o = -12; o <= 12; o += 0.37) {
    const double n = p.pixelsAt(o);
    // The disc's pixels are those whose centres lie within r. Eroded by o its radius is r - o, to within the
    // digital outline's fraction of a pixel: across an outline at an angle to the pixel grid the nearest pixel
    // outside lies nearer than half a pixel past it, so erosions of the pixels (OpenCV's, below, as this one) take
    // up to 0.4 px more than the circle loses. The margin is measured and applied in this same metric.
    CHECK(std::sqrt(n / std::numbers::pi) == Approx(r - o).margin(0.4));
    CHECK(n <= last);
    last = n;
    const auto back = p.offsetFor(n);
    REQUIRE(back);
    CHECK(*back == Approx(o).margin(0.01));
  }
  CHECK_FALSE(p.offsetFor(0.5 * std::numbers::pi * 4 * r * r * 4));  // beyond kMaxPx of dilation
}

TEST_CASE("a margin measured on one mask and applied to another gives the other's outline", "[mask_margin]") {
  // A detector's masks 5.6 px wide of every defect; one defect's outline shown by the image (the refined region),
  // another's not: its mask eroded by the margin the first one measured holds its true pixels.
  const cv::Size size(400, 300);
  for (double margin : {-2.3, 1.7, 5.6}) {
    const cv::Mat maskA = disc(size, {120.3, 140.6}, 45.2 + margin), trueA = disc(size, {120.3, 140.6}, 45.2);
    const auto o = quantify::MarginProfile(maskA, cv::boundingRect(maskA)).offsetFor(cv::countNonZero(trueA));
    REQUIRE(o);
    CHECK(*o == Approx(margin).margin(0.4));
    const cv::Mat maskB = disc(size, {290.8, 150.1}, 17.9 + margin), trueB = disc(size, {290.8, 150.1}, 17.9);
    const quantify::MarginProfile b(maskB, cv::boundingRect(maskB));
    // As drawn the mask is 20-72 % off; eroded by the measured margin, within 2 %.
    CHECK(b.pixelsAt(*o) == Approx(cv::countNonZero(trueB)).epsilon(0.02));
  }
}

TEST_CASE("a jittered blob eroded by OpenCV holds what its margin profile says", "[mask_margin]") {
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<double> jitter(-6, 6);
  std::vector<cv::Point> poly;
  for (int k = 0; k < 40; ++k) {
    const double a = 2 * std::numbers::pi * k / 40, rad = 55 + jitter(rng);
    poly.emplace_back(int(std::lround(150 + 1.6 * rad * std::cos(a))), int(std::lround(120 + rad * std::sin(a))));
  }
  cv::Mat m = cv::Mat::zeros(240, 300, CV_8U);
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{poly}, 255);
  const quantify::MarginProfile p(m, cv::boundingRect(m));
  for (int k : {2, 4, 7}) {
    // Erosion by a disc of radius k (OpenCV's elliptic kernel, 2k + 1 across): the pixels within k of the outside.
    cv::Mat e;
    cv::erode(m, e, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * k + 1, 2 * k + 1}));
    CHECK(p.pixelsAt(k) == Approx(cv::countNonZero(e)).epsilon(0.02));
    cv::Mat d;
    cv::dilate(m, d, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * k + 1, 2 * k + 1}));
    CHECK(p.pixelsAt(-k) == Approx(cv::countNonZero(d)).epsilon(0.02));
  }
}

TEST_CASE("a mask cut by the image's border is not eroded along the border", "[mask_margin]") {
  // 40 x 40 px against the left edge and the top: only its right and bottom sides are outline.
  cv::Mat m = cv::Mat::zeros(120, 160, CV_8U);
  m(cv::Rect(0, 0, 40, 40)).setTo(255);
  const quantify::MarginProfile p(m, cv::boundingRect(m));
  CHECK(p.pixelsAt(5) == Approx(35.0 * 35.0).epsilon(0.005));
  // Dilated by 5: the quarter disc at the corner rounds it.
  CHECK(p.pixelsAt(-5) == Approx(45.0 * 45.0 - 25 + std::numbers::pi * 25 / 4).epsilon(0.01));
}

TEST_CASE("the run's mask margin is the checked views' median, from enough of them", "[mask_margin]") {
  using quantify::MarginSample;
  CHECK_FALSE(quantify::calibrateMargin({}).calibrated);
  // Three views of one defect: not the detector's margin, that defect's.
  CHECK_FALSE(quantify::calibrateMargin({{1, 5.0}, {1, 5.2}, {1, 5.1}}).calibrated);
  CHECK_FALSE(quantify::calibrateMargin({{1, 5.0}, {2, 5.2}}).calibrated);
  const auto m = quantify::calibrateMargin({{1, 5.8}, {1, 6.0}, {2, 6.2}, {3, 6.1}, {3, 19.0}});
  REQUIRE(m.calibrated);
  CHECK(m.views == 5);
  CHECK(m.defects == 3);
  CHECK(m.px == Approx(6.1));
  CHECK(m.spreadPx == Approx(quantify::MaskMargin::kMinSpreadPx));  // 1.4826 * 0.1: floored
  const auto w = quantify::calibrateMargin({{1, -2.0}, {2, 0.0}, {3, 2.0}, {4, 4.0}});
  CHECK(w.px == Approx(2.0));  // the upper median
  CHECK(w.spreadPx == Approx(1.4826 * 2.0));
}
