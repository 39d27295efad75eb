// Camera trajectories over a synthetic scene, as world->RGB-camera poses.
//   robot     stations along the structure (< 1 m apart), three tilts per station (up, level, down), the
//             standoff to the face in front drawn per station from [standoffMin, standoffMax] (paper 000 §3.2)
//   handheld  one smooth pass with sway and per-frame jitter
#pragma once
#include <random>
#include <string>
#include <vector>

#include "geom/pose.h"
#include "scene.h"

namespace dm::synth {

struct TrajectoryOptions {
  std::string kind = "robot";
  int frames = 0;            // 0: the preset's default
  double standoffMin = 500;  // mm
  double standoffMax = 700;  // mm
  double tiltDeg = 22;       // robot: up and down tilt
};

int defaultFrames(const std::string& preset, const std::string& kind);

std::vector<geom::Pose> makeTrajectory(const Scene& scene, const TrajectoryOptions& options, std::mt19937_64& rng);

}  // namespace dm::synth
