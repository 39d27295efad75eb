// Procedural concrete: multi-scale value noise (mottling), aggregate speckle, bug holes, formwork joints and
// tie holes on walls, explicit stains; and the class-typical look of each defect class. Deterministic per
// seed: a pure function of (surface, s, t). Albedo is linear RGB in [0, 1].
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "defects.h"
#include "photometry.h"
#include "scene.h"

namespace dm::synth {

// Hash-based noise, deterministic across platforms.
std::uint32_t hash3(std::int64_t x, std::int64_t y, std::uint32_t seed);
double valueNoise(double x, double y, std::uint32_t seed);  // [0, 1)
// hash3 mapped into (0, 1).
inline double unitHash(std::int64_t a, std::int64_t b, std::uint32_t seed) {
  return (hash3(a, b, seed) + 0.5) / 4294967296.0;
}

// Things on the surface a defect detector mistakes for defects (paper 000: lighting, stains, joints).
struct Distractor {
  enum Kind { Stain, Joint, TieHole } kind;
  int surface;
  Eigen::Vector2d a, b;  // stain: centre and radii; joint: the segment's ends; tie hole: centre and (r, r)
  double angle = 0;      // stain: orientation
};

class Texture {
 public:
  Texture(const Scene& scene, std::uint64_t seed, const Photometry& photometry);
  // Concrete albedo without defects.
  Eigen::Vector3d concrete(int surface, double s, double t) const;
  // The albedo with defect `d` applied at (s, t) (which lies inside d).
  Eigen::Vector3d withDefect(const Eigen::Vector3d& base, const Defect& d, int surface, double s, double t) const;
  const std::vector<Distractor>& distractors() const { return distractors_; }

 private:
  const Scene& scene_;
  std::uint32_t seed_;
  std::vector<double> tone_;  // per surface
  double gain_ = 1;           // texture contrast
  std::vector<Distractor> distractors_;
};

}  // namespace dm::synth
