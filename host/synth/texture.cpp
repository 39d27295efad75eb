#include "texture.h"

#include <cmath>
#include <random>

namespace dm::synth {

using Eigen::Vector2d;
using Eigen::Vector3d;

std::uint32_t hash3(std::int64_t x, std::int64_t y, std::uint32_t seed) {
  std::uint64_t h = seed * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<std::uint64_t>(x) * 0xC2B2AE3D27D4EB4Full;
  h = (h ^ (h >> 31)) * 0xBF58476D1CE4E5B9ull;
  h ^= static_cast<std::uint64_t>(y) * 0x94D049BB133111EBull;
  h = (h ^ (h >> 29)) * 0xBF58476D1CE4E5B9ull;
  h ^= h >> 32;
  return static_cast<std::uint32_t>(h);
}

namespace {
double u01(std::uint32_t h) { return (h >> 8) * (1.0 / 16777216.0); }
double smooth(double f) { return f * f * (3 - 2 * f); }
double fbm(double x, double y, std::uint32_t seed, int octaves) {
  double sum = 0, amp = 0.5, norm = 0;
  for (int i = 0; i < octaves; ++i) {
    sum += amp * valueNoise(x, y, seed + 101 * i);
    norm += amp;
    x *= 2.03;
    y *= 2.03;
    amp *= 0.5;
  }
  return sum / norm;
}
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double valueNoise(double x, double y, std::uint32_t seed) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = smooth(x - fx), ty = smooth(y - fy);
  const double a = u01(hash3(ix, iy, seed)), b = u01(hash3(ix + 1, iy, seed));
  const double c = u01(hash3(ix, iy + 1, seed)), d = u01(hash3(ix + 1, iy + 1, seed));
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}

Texture::Texture(const Scene& scene, std::uint64_t seed, const Photometry& ph)
    : scene_(scene), seed_(static_cast<std::uint32_t>(seed * 2654435761u + 17)), gain_(ph.textureGain) {
  std::mt19937_64 rng(seed ^ 0x7E57u);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t i = 0; i < scene.surfaces.size(); ++i) tone_.push_back(ph.toneMin + (ph.toneMax - ph.toneMin) * u(rng));
  for (const auto& band : scene.inspected) {
    const Surface& f = scene.surfaces[band.surface];
    // Stains: a few per band, 60-300 mm.
    const int stains = 1 + static_cast<int>(u(rng) * 3);
    for (int k = 0; k < stains; ++k) {
      const Vector2d c(band.s0 + u(rng) * (band.s1 - band.s0), band.t0 + u(rng) * (band.t1 - band.t0));
      distractors_.push_back(
          {Distractor::Stain, band.surface, c, Vector2d(60 + 240 * u(rng), 40 + 160 * u(rng)), u(rng) * kPi});
    }
    // Formwork joints (vertical every 1200 mm, horizontal every 600 mm) and tie holes, on vertical faces.
    if (std::abs(f.v.y()) < 0.9 || f.width < 400) continue;
    for (double s = 1200; s < f.width; s += 1200)
      if (s > band.s0 && s < band.s1)
        distractors_.push_back({Distractor::Joint, band.surface, Vector2d(s, band.t0), Vector2d(s, band.t1)});
    for (double t = 600; t < f.height; t += 600)
      if (t > band.t0 && t < band.t1)
        distractors_.push_back({Distractor::Joint, band.surface, Vector2d(band.s0, t), Vector2d(band.s1, t)});
    for (double s = 600; s < f.width; s += 1200)
      for (double t = 300; t < f.height; t += 600)
        if (s > band.s0 && s < band.s1 && t > band.t0 && t < band.t1)
          distractors_.push_back({Distractor::TieHole, band.surface, Vector2d(s, t), Vector2d(11, 11)});
  }
}

Vector3d Texture::concrete(int surface, double s, double t) const {
  const std::uint32_t sd = seed_ + 7919u * static_cast<std::uint32_t>(surface);
  const double tone = tone_[surface];
  double g = 0;     // the texture's deviation from the tone, scaled by the scene's texture contrast below
  double mult = 1;  // dark marks (bug holes, tie holes)
  g += 0.14 * (fbm(s / 600, t / 600, sd, 3) - 0.5);  // mottling
  g += 0.07 * (valueNoise(s / 45, t / 45, sd + 11) - 0.5);
  g += 0.10 * (valueNoise(s / 5, t / 5, sd + 23) - 0.5);      // fine grain
  g += 0.06 * (valueNoise(s / 0.8, t / 0.8, sd + 29) - 0.5);  // sand grain, visible at 4K
  // Aggregate and sand: at most one irregular spot per cell, at two scales (3 mm and 9 mm cells), jittered
  // positions, radii and tones, so no grid shows.
  for (int layer = 0; layer < 2; ++layer) {
    const double cell = layer == 0 ? 3.0 : 9.0;
    const std::uint32_t ls = sd + 31 + 1000u * static_cast<std::uint32_t>(layer);
    const auto cx = static_cast<std::int64_t>(std::floor(s / cell)),
               cy = static_cast<std::int64_t>(std::floor(t / cell));
    if (u01(hash3(cx, cy, ls)) > (layer == 0 ? 0.45 : 0.6)) continue;
    const double rmax = (layer == 0 ? 0.22 : 0.3) * cell;
    const double r = rmax * (0.35 + 0.65 * u01(hash3(cx, cy, ls + 3)));
    const double px = (cx + 0.5 + (0.5 - rmax / cell) * (2 * u01(hash3(cx, cy, ls + 5)) - 1)) * cell;
    const double py = (cy + 0.5 + (0.5 - rmax / cell) * (2 * u01(hash3(cx, cy, ls + 7)) - 1)) * cell;
    const double ang = std::atan2(t - py, s - px);
    const double wobble = 1 + 0.12 * std::sin(2 * ang + 6.28 * u01(hash3(cx, cy, ls + 9))) +
                          0.07 * std::sin(3 * ang + 6.28 * u01(hash3(cx, cy, ls + 13)));
    const double d2 = (s - px) * (s - px) + (t - py) * (t - py);
    if (d2 < r * r * wobble * wobble) g += 0.2 * (u01(hash3(cx, cy, ls + 11)) - 0.55);
  }
  // Bug holes: dark pores, one in eight 30 mm cells.
  {
    const auto cx = static_cast<std::int64_t>(std::floor(s / 30)), cy = static_cast<std::int64_t>(std::floor(t / 30));
    if (u01(hash3(cx, cy, sd + 53)) < 0.12) {
      const double px = (cx + 0.2 + 0.6 * u01(hash3(cx, cy, sd + 59))) * 30,
                   py = (cy + 0.2 + 0.6 * u01(hash3(cx, cy, sd + 61))) * 30;
      const double r = 0.8 + 1.7 * u01(hash3(cx, cy, sd + 67));
      if ((s - px) * (s - px) + (t - py) * (t - py) < r * r) mult *= 0.45;
    }
  }
  const Surface& f = scene_.surfaces[surface];
  if (std::abs(f.v.y()) > 0.9 && f.width >= 400) {  // formwork marks on vertical faces
    const double js = std::abs(std::remainder(s, 1200.0)), jt = std::abs(std::remainder(t, 600.0));
    if (js < 2.0 || jt < 2.0)
      g -= 0.07;
    else if (js < 3.0 || jt < 3.0)
      g += 0.04;
    const double hs = std::remainder(s - 600, 1200.0), ht = std::remainder(t - 300, 600.0);
    if (hs * hs + ht * ht < 121) mult *= 0.5;
  }
  // Texture contrast: deviations and dark marks scaled together.
  g = (tone + gain_ * g) * std::max(0.1, 1 - gain_ * (1 - mult));
  Vector3d c = g * Vector3d(1.02, 1.0, 0.95);
  for (const Distractor& d : distractors_) {
    if (d.kind != Distractor::Stain || d.surface != surface) continue;
    const double ca = std::cos(d.angle), sa = std::sin(d.angle);
    const double x = ((s - d.a.x()) * ca + (t - d.a.y()) * sa) / d.b.x();
    const double y = (-(s - d.a.x()) * sa + (t - d.a.y()) * ca) / d.b.y();
    const double r2 = x * x + y * y;
    if (r2 < 1.6) {
      const double w = std::exp(-2.2 * r2) * (0.7 + 0.6 * valueNoise(s / 25, t / 25, sd + 71));
      c = c.cwiseProduct(Vector3d::Ones() - w * Vector3d(0.22, 0.25, 0.3));
    }
  }
  return c.cwiseMax(0.0).cwiseMin(1.0);
}

Vector3d Texture::withDefect(const Vector3d& base, const Defect& d, int surface, double s, double t) const {
  const std::uint32_t sd = seed_ + 104729u * static_cast<std::uint32_t>(d.id + 1);
  const double n3 = valueNoise(s / 3, t / 3, sd), n12 = valueNoise(s / 12, t / 12, sd + 1);
  Vector3d c = base;
  switch (d.cls) {
    case 0:  // crack: a dark gap reflecting a fraction of the concrete around it, varying along the crack
      return base * d.reflectanceAt(Vector2d(s, t));
    case 1:  // detachment: a lighter, smoother skin
      return (0.5 * base + 0.5 * Vector3d::Constant(0.62 + 0.05 * n12)).cwiseMin(1.0);
    case 2:  // spalling: darker, rough
      return base * (0.55 + 0.3 * n3);
    case 3: {  // rebar exposure: rusty spall with bars (horizontal bars every 150 mm, 16 mm thick)
      c = (0.5 * base * (0.6 + 0.3 * n3) + 0.5 * Vector3d(0.45, 0.26, 0.14));
      if (std::abs(std::remainder(t, 150.0)) < 8) c = Vector3d(0.32, 0.16, 0.08) * (0.8 + 0.4 * n3);
      return c;
    }
    case 4: {  // material separation: honeycomb of dark voids
      const auto cx = static_cast<std::int64_t>(std::floor(s / 4)), cy = static_cast<std::int64_t>(std::floor(t / 4));
      const bool pore = u01(hash3(cx, cy, sd + 5)) < 0.45;
      return base * (pore ? 0.35 : 0.8 + 0.2 * n3);
    }
    case 5:  // damage: broken, high-contrast
      return base * (0.45 + 0.6 * n3 * n12);
    case 6: {  // leak: a wet streak, darker towards its top
      const double along = (t - d.lo.y()) / std::max(1.0, d.hi.y() - d.lo.y());
      return base.cwiseProduct(Vector3d(0.62, 0.64, 0.68)) * (1.0 - 0.2 * along + 0.12 * n12);
    }
    case 7:  // lifting: a slightly lighter bulge
      return (base * (1.12 + 0.05 * n12)).cwiseMin(1.0);
    case 8: {  // efflorescence: whitish deposit with vertical streaks
      const double streak = valueNoise(s / 6, t / 60, sd + 9);
      return 0.35 * base + 0.65 * Vector3d(0.9, 0.9, 0.87) * (0.85 + 0.15 * streak);
    }
    default:
      (void)surface;
      return base;
  }
}

}  // namespace dm::synth
