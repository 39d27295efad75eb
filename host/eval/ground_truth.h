// The synthetic generator's gt.json read back: surfaces and defects (exact geometry), for `defectmap eval`.
#pragma once
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "synth/defects.h"
#include "synth/scene.h"

namespace dm::eval {

// What the scene's detector may take for a defect (gt.json "distractors"; absent from older files): a stain
// (centre `a`, radii `b`, turned by `angle`), a formwork joint (the segment a-b) or a tie hole (centre `a`, radius
// b.x), on its surface (mm).
struct Distractor {
  int id = 0;
  std::string kind;  // "stain", "joint", "tie_hole"
  int surface = 0;
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
  double angle = 0;
  int framesSeen = -1, framesMasked = -1;  // -1: not recorded
  // Whether a point on its surface (s, t, mm) lies on it, within `toleranceMm` (a stain: of its visible extent,
  // 1.26 times its radii; a joint: of its 4 mm band; a tie hole: of 1.3 times its radius, as the simulated detector
  // draws them).
  bool contains(const Eigen::Vector2d& st, double toleranceMm) const;
};

// The simulator's defect-level proxy of what voting can reach with its detector (gt.json "detector_stats": a
// defect kept where half the frames that see a quarter of it detect it, whatever the class; random false
// positives left out of its precision).
struct DetectorProxy {
  double recallWithVoting = 0, precisionWithVoting = 0;
};

struct GroundTruth {
  synth::Scene scene;
  std::vector<synth::Defect> defects;
  std::vector<Distractor> distractors;
  std::optional<DetectorProxy> proxy;  // absent when the file has no detector_stats
  // The distractor a world point (mm) lies on, within `toleranceMm` (and of its surface plane); -1 none.
  int distractorAt(const Eigen::Vector3d& p, double toleranceMm) const;
  std::unique_ptr<synth::DefectIndex> index;
  // GT defects a world point (mm) lies on, within `toleranceMm` of their geometry (and of their surface plane).
  std::vector<int> near(const Eigen::Vector3d& p, double toleranceMm) const;
};

// Throws io::FormatError naming the file and the problem.
GroundTruth readGroundTruth(const std::filesystem::path& file);

}  // namespace dm::eval
