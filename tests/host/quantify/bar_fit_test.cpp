// The blurred-bar model fitted to stacks of profiles drawn from it with noise, on seeded, awkward cases: wide
// and thin bars, faint and dark, sharp and blurred, off centre, with the blur fitted and held. What the fit must
// do: find C, w and sigma where the profile shows them, the deficit C w always, and say honestly how well.
#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <random>

#include "quantify/bar_fit.h"

using namespace dm::quantify;

namespace {

struct Truth {
  double w, c, sigma, x0;
};

double modelAt(const Truth& t, double s) {
  const auto Phi = [](double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); };
  return 1 - t.c * (Phi((s - t.x0 + t.w / 2) / t.sigma) - Phi((s - t.x0 - t.w / 2) / t.sigma));
}

// `count` profiles of the bar, sampled every 0.5 px over +-(w/2 + 12) px, each with its own sub-sample shift and
// white noise of `noise` per pixel (one independent value a pixel, interpolated as an image's samples are).
std::vector<CrackProfile> profilesOf(const Truth& t, int count, double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, noise);
  std::uniform_real_distribution<double> shift(-0.25, 0.25);
  std::vector<CrackProfile> out;
  for (int k = 0; k < count; ++k) {
    CrackProfile p;
    const double R = t.w / 2 + 12, sh = shift(rng);
    std::vector<double> px;
    for (int i = 0; i <= 2 * static_cast<int>(R) + 2; ++i) px.push_back(g(rng));
    for (double s = -R; s <= R; s += 0.5) {
      const double u = s + R, f = u - std::floor(u);
      const std::size_t i = static_cast<std::size_t>(u);
      p.s.push_back(static_cast<float>(s + sh));
      p.v.push_back(static_cast<float>(modelAt(t, s + sh) + px[i] * (1 - f) + px[i + 1] * f));
    }
    p.windowPx = t.w + 6 * t.sigma + 2;
    out.push_back(std::move(p));
  }
  return out;
}

std::optional<BarFit> fitOf(const std::vector<CrackProfile>& ps, double blur, double noise) {
  std::vector<const CrackProfile*> ptr;
  for (const auto& p : ps) ptr.push_back(&p);
  return fitBar(stackProfiles(ptr), blur, 0.1 * blur, noise);
}

}  // namespace

TEST_CASE("bar fit: wide bars show contrast, width and blur", "[quantify][bar_fit]") {
  std::mt19937_64 rng(0xBA5);
  for (const Truth t : {Truth{6, 0.8, 0.7, 0.3}, Truth{9, 0.45, 1.4, -0.6}, Truth{4.5, 0.6, 1.0, 0.0}, Truth{14, 0.93, 0.45, 1.1}}) {
    const auto ps = profilesOf(t, 8, 0.02, rng);
    const auto f = fitOf(ps, 0, 0.02);
    INFO("w " << t.w << " C " << t.c << " sigma " << t.sigma);
    REQUIRE(f);
    CHECK(std::abs(f->contrast - t.c) <= 0.04);
    CHECK(std::abs(f->width - t.w) <= 0.05 * t.w + 0.1);
    CHECK(std::abs(f->blur - t.sigma) <= 0.15 + 0.1 * t.sigma);
    CHECK(std::abs(f->deficit - t.c * t.w) <= 0.03 * t.c * t.w + 0.05);
    CHECK(std::abs(f->x0 - t.x0) <= 0.3);
  }
}

TEST_CASE("bar fit: thin bars give the deficit, and say that C and w are not apart", "[quantify][bar_fit]") {
  std::mt19937_64 rng(0x7A1);
  for (const Truth t : {Truth{0.4, 0.7, 1.2, 0}, Truth{0.8, 0.5, 1.0, 0.4}, Truth{1.2, 0.9, 1.5, -0.3}}) {
    const auto ps = profilesOf(t, 6, 0.02, rng);
    INFO("w " << t.w << " C " << t.c << " sigma " << t.sigma);
    const auto f = fitOf(ps, t.sigma, 0.02);
    REQUIRE(f);
    CHECK(std::abs(f->deficit - t.c * t.w) <= 3 * f->deficitSigma + 0.02);
    // The contrast of a bar under a blur is not pinned: the fit does not call it resolved, or it is right.
    INFO("fit C " << f->contrast << " +- " << f->contrastSigma << " w " << f->width << " +- " << f->widthSigma);
    CHECK((!f->resolved() || std::abs(f->contrast - t.c) <= 3 * f->contrastSigma));
  }
}

TEST_CASE("bar fit: with the blur held, C and w apart down to about a blur, and honest sigmas", "[quantify][bar_fit]") {
  std::mt19937_64 rng(0x5151);
  int inside = 0, total = 0, resolved = 0, contrastInside = 0;
  for (int rep = 0; rep < 40; ++rep) {
    std::uniform_real_distribution<double> u(0, 1);
    const Truth t{1.5 + 4 * u(rng), 0.35 + 0.6 * u(rng), 0.6 + 0.8 * u(rng), u(rng) - 0.5};
    const auto ps = profilesOf(t, 6, 0.03, rng);
    const auto f = fitOf(ps, t.sigma, 0.03);
    REQUIRE(f);
    ++total;
    inside += std::abs(f->width - t.w) <= 1.96 * f->widthSigma;
    if (t.w >= 2.5 * t.sigma) CHECK(std::abs(f->contrast - t.c) <= 0.1);
    if (f->resolved()) ++resolved, contrastInside += std::abs(f->contrast - t.c) <= 1.96 * f->contrastSigma;
  }
  // 95 % intervals: about 38 of 40 inside; fewer than 32 would say the stated sigma is too small.
  CHECK(inside >= 32);
  CHECK(resolved >= 20);
  CHECK(contrastInside >= 0.8 * resolved);
  WARN("width inside its 95 % interval " << inside << " of " << total << "; contrast of the resolved ones "
                                          << contrastInside << " of " << resolved);
}

TEST_CASE("bar fit: a stack without a crack or with too few samples gives nothing", "[quantify][bar_fit]") {
  std::mt19937_64 rng(3);
  auto ps = profilesOf(Truth{3, 0.0, 1, 0}, 5, 0.0, rng);
  CHECK_FALSE(fitOf(ps, 0, 0.01));  // flat: no darkening to fit
  CrackProfile few;
  for (int i = 0; i < 5; ++i) few.s.push_back(i * 0.5f), few.v.push_back(0.5f);
  few.windowPx = 4;
  CHECK_FALSE(fitOf({few}, 0, 0.01));
}
