// How the synthetic camera turns radiance into pixels, and how bright and textured the concrete and the
// cracks are: drawn per scene (and per crack) from wide ranges, so an estimator tested on these images cannot
// lean on any one value; every draw is recorded in gt.json. The estimator is never handed any of it (the
// images' declared transfer curve is the one exception: it is a camera property a dataset states, written to
// dataset.json as "transfer").
#pragma once
#include <cstdint>
#include <string>

#include "core/transfer.h"

namespace dm::synth {

struct Photometry {
  TransferCurve transfer;
  double blurSigmaPx = 0;       // Gaussian point spread of the optics (RGB pixels), besides pixel integration
  double readNoiseDn = 0;       // additive noise (8-bit units, sigma)
  double shotNoise = 0;         // signal-dependent noise: sigma = shotNoise * sqrt(value) (8-bit units)
  double vignetting = 0;        // radiance scaled by (1 - v) + v cos^4(off-axis angle)
  double exposureMin = 0, exposureMax = 0;  // per-frame exposure drawn between these
  int jpegQuality = 0;          // 0: PNG images; else JPEG at this quality
  double toneMin = 0, toneMax = 0;  // background albedo of a surface drawn between these
  double textureGain = 1;       // contrast of the concrete's texture (mottling, grain, aggregate, pores)
  double crackReflectanceMin = 0, crackReflectanceMax = 0;  // crack interior / surface, drawn per crack
  double crackReflectanceVariation = 0;  // relative amplitude of its variation along a crack
};

// "random" draws from the ranges; anything else fixes that property.
struct PhotometryOptions {
  std::string transfer = "random";  // random | linear | srgb | gamma:G
  std::string blur = "random";      // random | sigma in px
  std::string jpeg = "random";      // random | 0 (PNG) | quality 1..100
};

// Deterministic per seed (its own random stream: the scene's geometry and poses do not depend on it).
Photometry drawPhotometry(const PhotometryOptions& options, std::uint64_t seed);

}  // namespace dm::synth
