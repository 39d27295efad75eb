#include "photometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <stdexcept>

namespace dm::synth {

namespace {

// The whole text as a number, or nothing.
std::optional<double> wholeNumber(const std::string& text) {
  std::size_t used = 0;
  try {
    const double x = std::stod(text, &used);
    if (used == text.size()) return x;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

}  // namespace

Photometry drawPhotometry(const PhotometryOptions& o, std::uint64_t seed) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + 0x50F0);
  auto u = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  Photometry p;
  // Draw everything first, in a fixed order, so fixing one property leaves the others as they were.
  const double kind = u(0, 1), gamma = u(1.8, 2.4), blur = u(0.4, 1.5), jpegDraw = u(0, 1), quality = u(70, 95);
  p.transfer = kind < 1.0 / 3 ? TransferCurve{TransferCurve::Linear, 1} : kind < 2.0 / 3 ? TransferCurve{TransferCurve::Srgb, 2.2}
                                                                                : TransferCurve{TransferCurve::Gamma, gamma};
  p.blurSigmaPx = blur;
  p.jpegQuality = jpegDraw < 0.5 ? 0 : static_cast<int>(std::lround(quality));
  p.readNoiseDn = u(0.5, 3.0);
  p.shotNoise = u(0.0, 0.25);
  p.vignetting = u(0.0, 0.5);
  const double e = u(0.55, 1.0);
  p.exposureMin = e;
  p.exposureMax = e * u(1.1, 1.5);
  const double tone = u(0.32, 0.62);
  p.toneMin = tone;
  p.toneMax = tone + u(0.02, 0.12);
  p.textureGain = u(0.6, 1.6);
  p.crackReflectanceMin = 0.05;
  p.crackReflectanceMax = 0.6;
  p.crackReflectanceVariation = u(0.0, 0.3);
  if (o.transfer != "random") p.transfer = TransferCurve::parse(o.transfer);
  if (o.blur != "random") {
    const auto sigma = wholeNumber(o.blur);
    if (!sigma || !(*sigma >= 0 && *sigma <= 10))
      throw std::invalid_argument("blur '" + o.blur + "': expected random or a sigma in pixels from 0 to 10");
    p.blurSigmaPx = *sigma;
  }
  if (o.jpeg != "random") {
    const auto q = wholeNumber(o.jpeg);
    if (!q || *q != std::floor(*q) || *q < 0 || *q > 100)
      throw std::invalid_argument("jpeg '" + o.jpeg + "': expected random, 0 (PNG) or a quality from 1 to 100");
    p.jpegQuality = static_cast<int>(*q);
  }
  return p;
}

}  // namespace dm::synth
