// The synthetic generator's gt.json read back: surfaces and defects (exact geometry), for `defectmap eval`.
#pragma once
#include <filesystem>
#include <memory>
#include <vector>

#include "synth/defects.h"
#include "synth/scene.h"

namespace dm::eval {

struct GroundTruth {
  synth::Scene scene;
  std::vector<synth::Defect> defects;
  std::unique_ptr<synth::DefectIndex> index;
  // GT defects a world point (mm) lies on, within `toleranceMm` of their geometry (and of their surface plane).
  std::vector<int> near(const Eigen::Vector3d& p, double toleranceMm) const;
};

// Throws io::FormatError naming the file and the problem.
GroundTruth readGroundTruth(const std::filesystem::path& file);

}  // namespace dm::eval
