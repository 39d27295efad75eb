// Crop Mode: the tile grid, and predictions merged back into the pixels of the untiled rasterization.
#include "detect/tiles.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <random>

using namespace dm::detect;

TEST_CASE("the tile grid covers the image with the asked overlap", "[detect][tiles]") {
  const auto tiles = tileGrid(1001, 601, 2, 3, 150);
  REQUIRE(tiles.size() == 6);
  cv::Mat covered = cv::Mat::zeros(601, 1001, CV_8U);
  for (const auto& t : tiles) covered(t.rect) += 1;
  CHECK(cv::countNonZero(covered) == 1001 * 601);
  CHECK(tiles[0].rect == cv::Rect(0, 0, 333 + 150, 300 + 150));
  CHECK(tiles[4].rect.x == 333 - 150);
  CHECK_THROWS_AS(tileGrid(10, 10, 0, 2, 0), MaskError);
  CHECK_THROWS_AS(tileGrid(10, 10, 2, 2, -1), MaskError);
}

TEST_CASE("a defect spanning tiles merges back into the pixels of the untiled rasterization", "[detect][tiles]") {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  const int W = 640, H = 360;
  for (int trial = 0; trial < 10; ++trial) {
    // An irregular region near the centre, crossing the 2x2 grid's inner borders.
    std::vector<cv::Point2d> poly;
    const cv::Point2d c(W / 2 + 60 * (u(rng) - 0.5), H / 2 + 40 * (u(rng) - 0.5));
    for (int k = 0; k < 40; ++k) {
      const double a = 2 * M_PI * k / 40, r = 40 + 90 * u(rng);
      poly.emplace_back(c.x + r * std::cos(a), c.y + 0.7 * r * std::sin(a));
    }
    MaskInstance whole;
    whole.cls = 2;
    whole.polygons = {poly};
    const cv::Mat untiled = rasterize({whole}, W, H);
    for (int overlap : {0, 2, 150}) {
      // Each tile reports the part of the region it sees, as a tile-sized raster mask.
      std::vector<TilePrediction> preds;
      for (const Tile& t : tileGrid(W, H, 2, 2, overlap)) {
        MaskInstance local;
        local.cls = 2;
        local.pixels = (untiled(t.rect) > 0) * 255;
        preds.push_back({t, {local}});
      }
      INFO("trial " << trial << " overlap " << overlap);
      CHECK(cv::countNonZero(rasterize(mergeTiles(preds, W, H), W, H) != untiled) == 0);
    }
  }
  // A polygon a tile sees whole, in the tile's own coordinates, lands on the untiled pixels.
  const auto tiles = tileGrid(W, H, 2, 2, 150);
  MaskInstance inTile;
  inTile.cls = 0;
  inTile.polygons = {{{400.3, 20.7}, {450.1, 25.2}, {430.8, 90.4}}};
  const cv::Mat untiled = rasterize({inTile}, W, H);
  MaskInstance local = inTile;
  for (auto& p : local.polygons[0]) p -= cv::Point2d(tiles[1].rect.x, tiles[1].rect.y);
  CHECK(cv::countNonZero(rasterize(mergeTiles({{tiles[1], {local}}}, W, H), W, H) != untiled) == 0);
  CHECK(cv::countNonZero(untiled) > 1000);
}

TEST_CASE("tile raster masks are placed at their tile", "[detect][tiles]") {
  const auto tiles = tileGrid(100, 50, 1, 2, 5);
  MaskInstance m;
  m.cls = 8;
  m.pixels = cv::Mat::zeros(tiles[1].rect.size(), CV_8U);
  m.pixels.at<std::uint8_t>(3, 4) = 255;
  const cv::Mat r = rasterize(mergeTiles({{tiles[1], {m}}}, 100, 50), 100, 50);
  CHECK(r.at<std::uint16_t>(3, tiles[1].rect.x + 4) == 0x100);
  CHECK(cv::countNonZero(r) == 1);
  m.pixels = cv::Mat::zeros(3, 3, CV_8U);
  CHECK_THROWS_WITH(mergeTiles({{tiles[1], {m}}}, 100, 50), Catch::Matchers::ContainsSubstring("raster mask for a"));
}
