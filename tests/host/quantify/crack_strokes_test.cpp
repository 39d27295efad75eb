// A crack network's skeleton split into strokes through its junctions (quantify/crack_strokes.h), on bands drawn as
// a detector's masks are (15 px wide): a crossing, with and without a pinhole at its centre (thinning leaves that
// as two nodes round a small loop, and a chain that stops short of them); a crack and a branch 30 degrees off it;
// and the assignment of strokes to cracks, which must explain the most points rather than take the largest first.
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <set>

#include "quantify/crack_strokes.h"
#include "quantify/skeleton.h"

using namespace dm;

namespace {

constexpr int kBand = 15;
constexpr int kSpan = 22;  // 1.5 band widths, as the trace's measure takes it

cv::Point at(cv::Point2d c, double deg, double r) {
  return cv::Point(cvRound(c.x + r * std::cos(deg * M_PI / 180)), cvRound(c.y + r * std::sin(deg * M_PI / 180)));
}

// Which stroke holds the skeleton's pixels nearest `p`.
int strokeNear(const quantify::Skeleton& sk, const quantify::Strokes& st, cv::Point p) {
  double best = 1e300;
  int out = -2;
  for (std::size_t k = 0; k < sk.chains.size(); ++k)
    for (const auto& q : sk.chains[k].pixels)
      if (const double d = cv::norm(q - p); d < best) best = d, out = st.strokeOf[k];
  return out;
}

}  // namespace

TEST_CASE("strokes: each crack of a crossing runs straight through it, a pinhole at its centre or not") {
  for (const double angle : {90.0, 70.0, 50.0})
    for (const bool pinhole : {false, true}) {
      cv::Mat band = cv::Mat::zeros(600, 600, CV_8U);
      const cv::Point2d c(300, 300);
      cv::line(band, at(c, 180, 250), at(c, 0, 250), 255, kBand);
      cv::line(band, at(c, 180 + angle, 250), at(c, angle, 250), 255, kBand);
      if (pinhole) cv::circle(band, c, 2, 0, -1);
      const auto sk = quantify::skeletonize(band, 1.5);
      const auto st = quantify::strokesOf(sk, kSpan);
      INFO("angle " << angle << " pinhole " << pinhole << " strokes " << st.count);
      CHECK(st.count == 2);
      const int a = strokeNear(sk, st, at(c, 180, 200)), b = strokeNear(sk, st, at(c, 0, 200));
      const int e = strokeNear(sk, st, at(c, 180 + angle, 200)), f = strokeNear(sk, st, at(c, angle, 200));
      CHECK(a == b);
      CHECK(e == f);
      CHECK(a != e);
      CHECK(st.endJunctions[a].empty());
      CHECK(st.throughJunctions[a].size() == 1);
    }
}

TEST_CASE("strokes: a branch ends at the junction its crack runs through") {
  cv::Mat band = cv::Mat::zeros(500, 700, CV_8U);
  const cv::Point2d c(350, 300);
  cv::line(band, at(c, 180, 300), at(c, 0, 300), 255, kBand);
  cv::line(band, c, at(c, -30, 250), 255, kBand);
  const auto sk = quantify::skeletonize(band, 1.5);
  const auto st = quantify::strokesOf(sk, kSpan);
  REQUIRE(st.count == 2);
  const int crack = strokeNear(sk, st, at(c, 180, 250)), branch = strokeNear(sk, st, at(c, -30, 200));
  CHECK(strokeNear(sk, st, at(c, 0, 250)) == crack);
  CHECK(branch != crack);
  REQUIRE(st.endJunctions[branch].size() == 1);
  CHECK(st.throughJunctions[crack] == st.endJunctions[branch]);
  // A crack whose points lie along both (the clustering gave it its branch) is measured for the crack only; with
  // another crack's points along the branch, each gets its own.
  std::vector<int> bins(2, 0);
  bins[crack] = 60, bins[branch] = 25;
  std::vector<std::vector<int>> one(1, std::vector<int>(2, 0));
  one[0][crack] = 55, one[0][branch] = 20;
  CHECK(quantify::assignStrokes(st, one, bins) == std::vector<int>{crack == 0 ? 0 : -1, crack == 1 ? 0 : -1});
  // The branch's instance took half the crack's points with its own, the crack's instance the other half: the
  // largest claim (the branch's instance on the crack, 30) taken first would leave the branch unmeasured and the
  // crack's instance without a stroke; the assignment that explains the most gives each its own.
  std::vector<std::vector<int>> two(2, std::vector<int>(2, 0));
  two[0][crack] = 28;                        // the crack's instance: the left half
  two[1][crack] = 30, two[1][branch] = 24;   // the branch's instance: the right half and the branch
  std::vector<int> want(2);
  want[crack] = 0, want[branch] = 1;
  CHECK(quantify::assignStrokes(st, two, bins) == want);
}

TEST_CASE("strokes: a crack's pieces across a gap are all its own, under a third of a stroke is no claim") {
  cv::Mat band = cv::Mat::zeros(200, 800, CV_8U);
  cv::line(band, {20, 100}, {380, 100}, 255, kBand);
  cv::line(band, {420, 100}, {780, 100}, 255, kBand);
  const auto sk = quantify::skeletonize(band, 1.5);
  const auto st = quantify::strokesOf(sk, kSpan);
  REQUIRE(st.count == 2);
  const std::vector<int> bins{36, 36};
  CHECK(quantify::assignStrokes(st, {{30, 20}}, bins) == std::vector<int>{0, 0});
  // 10 of 36 bins is under the 30 % share: the second piece is not claimed while the crack has a stroke.
  CHECK(quantify::assignStrokes(st, {{30, 10}}, bins) == std::vector<int>{0, -1});
  // A crack given none takes the one it lies along most, whatever the share.
  CHECK(quantify::assignStrokes(st, {{30, 0}, {0, 8}}, bins) == std::vector<int>{0, 1});
}
