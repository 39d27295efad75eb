// A crack's contrast from the places where it is resolved (quantify/crack_width.h), on profiles drawn from the
// blurred-bar model itself (no renderer): a thin crack with one dark round spot on it (a pore, a tie hole) seen in
// three views holds three stretches that look resolved, all at one place; it is not resolved there, and takes the
// run's contrast from a crack that is resolved along its length.
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include "quantify/crack_width.h"

using namespace dm;

namespace {

// A straight crack along x on the plane z = 600 mm (camera frame), a profile every mm from x0 to x1, each drawn
// from the bar model with width `wPx(x)` and contrast `c(x)` under a blur of 1.2 px, with 1 % white noise; the
// surface 0.5 mm a pixel.
quantify::CrackMeasurement crackIn(double x0, double x1, double y, const std::function<std::pair<double, double>(double)>& bar,
                                   std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 0.01);
  const double blur = 1.2, step = 0.5;
  auto Phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  quantify::CrackMeasurement m;
  m.pixelSizeMm = 0.5;
  for (double x = x0; x <= x1; x += 1) {
    const auto [w, c] = bar(x);
    quantify::ViewProfile vp;
    vp.point = Eigen::Vector3d(x, y, 600);
    vp.mmPerPx = 0.5;
    vp.order = m.profiles.size();
    auto& p = vp.profile;
    double deficit = 0;
    for (double s = -15; s <= 15 + 1e-9; s += step) {
      const double v = 1 - c * (Phi((s + w / 2) / blur) - Phi((s - w / 2) / blur)) + noise(rng);
      p.s.push_back(static_cast<float>(s));
      p.v.push_back(static_cast<float>(v));
      if (std::abs(s) <= 8) deficit += (1 - v) * step;
    }
    p.deficitPx = deficit;
    p.deficitSigmaPx = 0.01 * std::sqrt(16.0);
    p.noise = 0.01;
    p.windowPx = 16;
    m.profiles.push_back(std::move(vp));
  }
  return m;
}

}  // namespace

TEST_CASE("a dark spot on a thin crack seen in three views is one place, not a resolved crack", "[quantify][crack][width]") {
  // The resolved crack: 6 px wide, contrast 0.8, over 100 mm. The thin one: 0.6 px (0.3 mm), contrast 0.7, with a
  // pore 8 px across and 0.45 deep at x = 52 mm (within one 5 mm cell).
  auto wide = [](double) { return std::pair{6.0, 0.8}; };
  auto thin = [](double x) { return std::abs(x - 52) < 2 ? std::pair{8.0, 0.45} : std::pair{0.6, 0.7}; };
  std::vector<quantify::CrackMeasurement> ms;
  for (std::uint64_t v = 0; v < 3; ++v) ms.push_back(crackIn(0, 100, 0, wide, 10 + v));
  for (std::uint64_t v = 0; v < 3; ++v) ms.push_back(crackIn(0, 200, 300, thin, 20 + v));
  std::vector<std::vector<quantify::CrackView>> views(2);
  for (int v = 0; v < 3; ++v) views[0].push_back({v, geom::Pose{}, &ms[v]}), views[1].push_back({v, geom::Pose{}, &ms[3 + v]});
  const quantify::CrackOptions o;
  const auto cal = quantify::calibrateWidths(views, o);
  REQUIRE(cal.blurMeasured);
  INFO("wide crack: contrast " << cal.cracks[0].contrast << " at " << cal.cracks[0].resolved << " places; thin crack: "
                               << cal.cracks[1].resolved << " places, contrast " << cal.cracks[1].contrast);
  CHECK(cal.cracks[0].shown);
  CHECK(std::abs(cal.cracks[0].contrast - 0.8) < 0.03);
  CHECK(cal.cracks[1].resolved == 1);  // the pore's cell, in all three views
  CHECK_FALSE(cal.cracks[1].shown);
  const auto f = quantify::fuseWidth(views[1], cal.cracks[1], cal, o);
  INFO("thin crack: " << f.mean.value << " +- " << f.mean.uncertainty << " mm (" << f.contrastSource << ", contrast " << f.contrast
                      << "), truth 0.3 mm");
  CHECK(f.contrastSource == "scene");
  // The truth times 0.7 / 0.8 (the run's contrast, not the crack's). Counted per stretch, the pore's three made
  // the crack's contrast 0.31 (its fit's) and the width 0.69 mm.
  CHECK(std::abs(f.mean.value - 0.3 * 0.7 / 0.8) < 0.03);
}

TEST_CASE("a crack's contrast is believed only where the stretches it says are resolvable mostly are", "[quantify][crack][width]") {
  // A thin dark crack (contrast 0.85, 0.7-1.9 px wide along its 400 mm) with four faint wide dips of texture on
  // it (8 px across, 0.33 deep), each filling its own 5 mm cell and seen in three views: four places that look
  // resolved, at contrast about 0.33. At that contrast a third of the crack would be three blurs wide, and none
  // of it resolves. A genuinely faint crack (contrast 0.4, 1-5 px wide) resolves where it is wide.
  auto wide = [](double) { return std::pair{6.0, 0.8}; };
  auto thinW = [](double x) { return 1.3 + 0.6 * std::sin(x / 20); };
  auto thin = [&](double x) {
    for (double xk : {52.0, 202.0, 352.0})
      if (std::abs(x - xk) <= 2) return std::pair{8.0, 0.33};
    return std::pair{thinW(x), 0.85};
  };
  auto faint = [](double x) { return std::pair{3.0 + 2.0 * std::sin(x / 15), 0.4}; };
  auto run = [&](const std::function<std::pair<double, double>(double)>& second, std::vector<quantify::CrackMeasurement>& ms) {
    for (std::uint64_t v = 0; v < 3; ++v) ms.push_back(crackIn(0, 100, 0, wide, 10 + v));
    for (std::uint64_t v = 0; v < 3; ++v) ms.push_back(crackIn(0, 400, 300, second, 30 + v));
    std::vector<std::vector<quantify::CrackView>> views(2);
    for (int v = 0; v < 3; ++v) views[0].push_back({v, geom::Pose{}, &ms[v]}), views[1].push_back({v, geom::Pose{}, &ms[3 + v]});
    auto cal = quantify::calibrateWidths(views, quantify::CrackOptions{});
    REQUIRE(cal.blurMeasured);
    return std::pair{views, cal};
  };
  const quantify::CrackOptions o;
  auto said = [](const quantify::CrackContrast& k) {
    std::ostringstream out;
    out << "contrast " << k.contrast << " at " << k.resolved << " places; " << k.resolvableResolved << " of " << k.resolvable
        << " resolvable stretches resolved";
    return out.str();
  };

  SECTION("a thin dark crack with faint dips on it takes the run's contrast") {
    std::vector<quantify::CrackMeasurement> ms;
    const auto [views, cal] = run(thin, ms);
    const auto& k = cal.cracks[1];
    INFO("thin crack: " << said(k));
    CHECK(k.resolved >= 3);  // the dips: without the test it would show its own contrast
    CHECK(k.contrast < 0.45);
    CHECK_FALSE(k.consistent);
    CHECK_FALSE(k.shown);
    const auto f = quantify::fuseWidth(views[1], k, cal, o);
    double truth = 0;
    for (int x = 0; x <= 400; ++x) truth += thinW(x) * 0.5 / 401;
    INFO("thin crack: " << f.mean.value << " mm (" << f.contrastSource << ", contrast " << f.contrast << "), truth " << truth << " mm");
    CHECK(f.contrastSource == "scene");
    // The truth times 0.85 / 0.8 (the run's contrast, not the crack's); its dips' contrast made it about 2.5 times the truth.
    CHECK(std::abs(f.mean.value - truth * 0.85 / 0.8) < 0.1 * truth);
  }
  SECTION("a faint crack resolved where it is wide keeps its contrast") {
    std::vector<quantify::CrackMeasurement> ms;
    const auto [views, cal] = run(faint, ms);
    const auto& k = cal.cracks[1];
    INFO("faint crack: " << said(k));
    CHECK(k.consistent);
    CHECK(k.shown);
    CHECK(std::abs(k.contrast - 0.4) < 0.05);
  }
}

TEST_CASE("a crack's max width is its widest stretch, not its noisiest step", "[quantify][crack][width]") {
  // 5 mm steps along 400 mm cracks, each step's width off by the texture under it (sd 0.3 mm, independent from
  // step to step): one crack 0.5 mm wide throughout, one widening from 0.25 to 1.25 mm. The first's steps' 90th
  // percentile is about 0.38 mm above its width; its max is its width. The second's is its widest stretch: the
  // 90th percentile of its width averaged over 35 mm, 1.15 mm.
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> texture(0, 0.3);
    for (const bool widening : {false, true}) {
      std::vector<quantify::WidthStep> steps;
      std::vector<double> raw;
      double sum = 0;
      for (int i = 0; i < 80; ++i) {
        const double truth = widening ? 0.25 + 1.0 * i / 79 : 0.5;
        steps.push_back({double(i), truth + texture(rng), 0.01});
        sum += steps.back().width, raw.push_back(steps.back().width);
      }
      std::sort(raw.begin(), raw.end());
      const double mean = sum / 80, truthMax = widening ? 0.25 + 71.0 / 79 : 0.5;
      const auto mx = quantify::maxWidthAlong(steps, mean, 0.05, 0.01);
      INFO((widening ? "widening" : "even") << " crack, seed " << seed << ": mean " << mean << ", max " << mx.value << " +- "
                                            << mx.uncertainty << " mm (truth " << truthMax << "); the steps' 90th percentile "
                                            << raw[71]);
      if (!widening) CHECK(raw[71] - truthMax > 0.25);  // the noise is there
      CHECK(std::abs(mx.value - truthMax) < 0.16);
      CHECK(std::abs(mx.value - truthMax) <= mx.uncertainty);
      CHECK(mx.value >= mean);
    }
  }
}
