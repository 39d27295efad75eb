// An area defect's region refined from the image (region_refine.h), on drawn scenes that are not the synthetic
// renderer's: a concave patch (an L with a round bite) on textured, shaded concrete, blurred and noisy, handed
// masks as a segmentation model gets them wrong (dilated, eroded, jittered). The refined region's area must come
// close to the patch's where the mask's is far off; with no difference in the image the mask must stand.
#include "quantify/region_refine.h"

#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>

using namespace dm;

namespace {

// The patch: an L-shaped polygon with a round bite out of its corner (CV_8U, 255 inside).
cv::Mat patchShape(cv::Size size) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  const std::vector<cv::Point> l = {{150, 90}, {330, 90}, {330, 160}, {230, 160}, {230, 260}, {150, 260}};
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{l}, 255);
  cv::circle(m, {232, 162}, 30, 0, cv::FILLED);
  return m;
}

// Concrete: grey with a slow shading and pixel texture; the patch in `patchBgr` with its own texture; blurred
// (sigma 1.2 px) and with sensor noise.
cv::Mat scene(const cv::Mat& shape, cv::Scalar patchBgr, std::uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<float> tex(0, 11), noise(0, 3);
  cv::Mat img(shape.size(), CV_32FC3);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const float shade = 20.0f * std::sin(0.011f * x + 0.007f * y);
      const bool in = shape.at<uchar>(y, x) != 0;
      const float t = tex(rng);
      for (int k = 0; k < 3; ++k)
        img.at<cv::Vec3f>(y, x)[k] = static_cast<float>((in ? patchBgr[k] : 150.0 + 4 * k) + shade + t);
    }
  cv::GaussianBlur(img, img, cv::Size(), 1.2);
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      for (int k = 0; k < 3; ++k) img.at<cv::Vec3f>(y, x)[k] += noise(rng);
  cv::Mat out;
  img.convertTo(out, CV_8UC3);
  return out;
}

cv::Mat grown(const cv::Mat& m, int r) {
  cv::Mat out;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * std::abs(r) + 1, 2 * std::abs(r) + 1});
  if (r > 0) cv::dilate(m, out, disc);
  else cv::erode(m, out, disc);
  return out;
}

// The mask's outline moved in and out by a smooth random wobble of up to `amp` px (a coarse model's outline).
cv::Mat jittered(const cv::Mat& m, double amp, std::uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<double> n(0, amp);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(m.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  double jx = 0, jy = 0;
  for (auto& c : contours)
    for (auto& p : c) {
      jx = 0.9 * jx + 0.1 * n(rng), jy = 0.9 * jy + 0.1 * n(rng);
      p += cv::Point(static_cast<int>(std::lround(3 * jx)), static_cast<int>(std::lround(3 * jy)));
    }
  cv::Mat out = cv::Mat::zeros(m.size(), CV_8U);
  cv::fillPoly(out, contours, 255);
  return out;
}

}  // namespace

TEST_CASE("a region refined from the image: dilated, eroded and jittered masks come to the patch's area",
          "[quantify][area][refine]") {
  const cv::Mat shape = patchShape({480, 360});
  const double truth = cv::countNonZero(shape);
  struct Look {
    const char* name;
    cv::Scalar bgr;
  };
  // Rusty and dark (rebar exposure, spalling), pale (efflorescence), and a faint damp stain 30 levels darker.
  for (const Look& look : {Look{"rust", {60, 95, 150}}, Look{"pale", {215, 220, 222}}, Look{"faint stain", {122, 126, 128}}}) {
    const cv::Mat img = scene(shape, look.bgr, 7);
    struct Case {
      const char* name;
      cv::Mat mask;
    };
    const Case cases[] = {{"dilated 4 px", grown(shape, 4)},
                          {"dilated 9 px", grown(shape, 9)},
                          {"eroded 3 px", grown(shape, -3)},
                          {"dilated 5 px, jittered", jittered(grown(shape, 5), 2.0, 11)},
                          {"eroded 2 px, jittered", jittered(grown(shape, -2), 2.0, 12)}};
    for (const auto& c : cases) {
      INFO(look.name << ", mask " << c.name);
      const double maskErr = cv::countNonZero(c.mask) / truth - 1;
      const auto r = quantify::refineRegion(img, c.mask, cv::boundingRect(c.mask));
      REQUIRE(r.refined);
      const double err = r.refinedPixels / truth - 1;
      INFO("mask " << maskErr * 100 << " %, refined " << err * 100 << " %");
      CHECK(std::abs(maskErr) > 0.05);  // the case is one a mask gets wrong
      CHECK(r.refinedPixels == cv::countNonZero(r.mask));
      // A faint stain in a mask 9 px too wide (38 % of it concrete) is beyond the cut: the colour model it fits
      // to the mask's inside takes the concrete in. What must hold there is that it is no worse than the mask.
      if (std::string(look.name) == "faint stain" && std::string(c.name) == "dilated 9 px") {
        CHECK(std::abs(err) <= std::abs(maskErr));
        continue;
      }
      CHECK(std::abs(err) < 0.015);
      // The refined region is the patch, not merely its size: most of it lies on the patch.
      CHECK(cv::countNonZero(r.mask & shape) > 0.97 * r.refinedPixels);
    }
  }
}

TEST_CASE("a small two-tone defect in a mask a few pixels too wide comes to its area", "[quantify][area][refine]") {
  // An exposed bar's look: a pale brown spalled patch about 140 x 70 px with a dark rust band along its lower
  // edge, on concrete; the mask 4-6 px too wide all round (a 640 px model's outline at 1080p), 18-27 % too large.
  // Fitted to the whole mask, the defect's colour model gets a component for the concrete in its margin and keeps
  // it; the cut seeded from the mask's core does not.
  cv::Mat shape = cv::Mat::zeros(360, 480, CV_8U);
  cv::ellipse(shape, {240, 180}, {70, 36}, 8, 0, 360, 255, cv::FILLED);
  const double truth = cv::countNonZero(shape);
  cv::Mat band = cv::Mat::zeros(shape.size(), CV_8U);
  band(cv::Rect(0, 198, 480, 162)).setTo(255);
  band &= shape;
  cv::Mat img = scene(shape, {105, 118, 134}, 21);
  const cv::Mat dark = scene(band, {65, 89, 121}, 22);
  dark.copyTo(img, band);
  cv::GaussianBlur(img, img, cv::Size(), 0.8);
  struct Case {
    const char* name;
    cv::Mat mask;
  };
  const Case cases[] = {{"dilated 4 px", grown(shape, 4)},
                        {"dilated 6 px", grown(shape, 6)},
                        {"dilated 5 px, jittered", jittered(grown(shape, 5), 1.5, 23)}};
  for (const auto& c : cases) {
    const double maskErr = cv::countNonZero(c.mask) / truth - 1;
    const auto r = quantify::refineRegion(img, c.mask, cv::boundingRect(c.mask));
    const double err = cv::countNonZero(r.mask) / truth - 1;
    INFO("mask " << c.name << ": " << maskErr * 100 << " %, " << (r.refined ? "refined " : r.reason + " ") << err * 100 << " %");
    CHECK(maskErr > 0.15);
    CHECK(r.refined);
    CHECK(std::abs(err) < 0.03);
  }
}

TEST_CASE("an exact mask is not moved", "[quantify][area][refine]") {
  const cv::Mat shape = patchShape({480, 360});
  for (const cv::Scalar& bgr : {cv::Scalar(60, 95, 150), cv::Scalar(215, 220, 222), cv::Scalar(122, 126, 128)}) {
    const auto r = quantify::refineRegion(scene(shape, bgr, 5), shape, cv::boundingRect(shape));
    INFO("look " << bgr << ": " << (r.refined ? "refined" : r.reason));
    CHECK(std::abs(cv::countNonZero(r.mask) / static_cast<double>(cv::countNonZero(shape)) - 1) < 0.005);
  }
}

TEST_CASE("a region with nothing in the image to refine it by keeps its mask", "[quantify][area][refine]") {
  const cv::Mat shape = patchShape({480, 360});
  const cv::Mat img = scene(shape, {150, 154, 158}, 9);  // the patch has the concrete's own colour
  const cv::Mat mask = grown(shape, 4);
  const auto r = quantify::refineRegion(img, mask, cv::boundingRect(mask));
  CHECK_FALSE(r.refined);
  CHECK(r.reason == "no contrast");
  CHECK(cv::countNonZero(r.mask) == cv::countNonZero(mask));
  quantify::RefineOptions off;
  off.enabled = false;
  CHECK_FALSE(quantify::refineRegion(scene(shape, {60, 95, 150}, 3), mask, cv::boundingRect(mask), off).refined);
  CHECK_FALSE(quantify::refineRegion(img, cv::Mat::zeros(img.size(), CV_8U), {0, 0, 1, 1}).refined);  // empty
}

// Honeycombing as a drawn pattern (not the renderer's): the patch is a grid of square cells, 6 or 9 px, a third to
// a half of them dark pores and the rest a matrix each cell of which is a little darker than the concrete or as
// pale; rotated, so the cells do not line up with the pixels. Its outermost cells are as often matrix as pore, and a cut by colour follows the
// outermost pores, inside the outline all round. The area must come to the patch's with exact, dilated, eroded
// and jittered masks: within 3.5 % each, 2 % mean.
TEST_CASE("a mottled defect (pores in a paler matrix) comes to its outline's area, not its outermost pores'",
          "[quantify][area][refine]") {
  const cv::Mat shape = patchShape({480, 360});
  const double truth = cv::countNonZero(shape);
  struct Look {
    int cellPx;
    double pores, poreShade, matrixLo, matrixHi, angleDeg;
    std::uint64_t seed;
  };
  double sumAbs = 0;  // over every look and mask
  int n = 0;
  for (const Look& look : {Look{6, 0.45, 0.40, 0.78, 1.02, 17, 31}, Look{9, 0.35, 0.30, 0.84, 1.0, -29, 32}}) {
    std::mt19937 rng(static_cast<unsigned>(look.seed));
    std::uniform_real_distribution<double> u(0, 1);
    std::map<std::pair<int, int>, double> cellShade;
    const double ca = std::cos(look.angleDeg * M_PI / 180), sa = std::sin(look.angleDeg * M_PI / 180);
    // The concrete (scene() above), its patch drawn the concrete's own colour, then the cells shaded inside it.
    cv::Mat img = scene(shape, {150, 154, 158}, look.seed);
    cv::Mat f;
    img.convertTo(f, CV_32FC3);
    cv::Mat shade(shape.size(), CV_32F, cv::Scalar(1));
    for (int y = 0; y < shape.rows; ++y)
      for (int x = 0; x < shape.cols; ++x) {
        if (!shape.at<uchar>(y, x)) continue;
        const int cx = static_cast<int>(std::floor((ca * x + sa * y) / look.cellPx)),
                  cy = static_cast<int>(std::floor((-sa * x + ca * y) / look.cellPx));
        auto it = cellShade.find({cx, cy});
        if (it == cellShade.end()) {
          const double matrix = look.matrixLo + (look.matrixHi - look.matrixLo) * u(rng);
          it = cellShade.emplace(std::pair{cx, cy}, u(rng) < look.pores ? look.poreShade : matrix).first;
        }
        shade.at<float>(y, x) = static_cast<float>(it->second);
      }
    cv::GaussianBlur(shade, shade, cv::Size(), 0.9);  // the optics, over the cells' edges
    for (int y = 0; y < f.rows; ++y)
      for (int x = 0; x < f.cols; ++x) f.at<cv::Vec3f>(y, x) *= shade.at<float>(y, x);
    f.convertTo(img, CV_8UC3);
    struct Case {
      const char* name;
      cv::Mat mask;
    };
    const Case cases[] = {{"exact", shape.clone()},
                          {"dilated 4 px", grown(shape, 4)},
                          {"dilated 8 px", grown(shape, 8)},
                          {"eroded 3 px", grown(shape, -3)},
                          {"dilated 5 px, jittered", jittered(grown(shape, 5), 2.0, 41)}};
    for (const auto& c : cases) {
      const double maskErr = cv::countNonZero(c.mask) / truth - 1;
      const auto r = quantify::refineRegion(img, c.mask, cv::boundingRect(c.mask));
      const double err = cv::countNonZero(r.mask) / truth - 1;
      INFO(look.cellPx << " px cells, mask " << c.name << ": " << maskErr * 100 << " %, "
                       << (r.refined ? "refined " : r.reason + " ") << err * 100 << " %");
      CHECK(std::abs(err) < 0.035);
      sumAbs += std::abs(err), ++n;
      // The outline comes out by one level all round, so where the cut was off in one place its area is right and
      // its outline a little off there: most of it still lies on the patch.
      CHECK(cv::countNonZero(r.mask & shape) > 0.94 * cv::countNonZero(r.mask));
    }
  }
  // Following the outermost pores, the cut alone came to 3.4 % mean (eroded masks 8 and 12 % small).
  CHECK(sumAbs / n < 0.02);
}
