// The synthetic `ci` scene as test fixtures use it: world, poses and the preset's sensor, and vote views
// over frames with full-resolution masks and depths.
#pragma once
#include <cstdint>
#include <vector>

#include "synth/render.h"
#include "synth/synth.h"
#include "synth/trajectory.h"
#include "vote/vote.h"

namespace dm::test {

struct CiWorld {
  synth::World world;
  std::vector<geom::Pose> poses;
  synth::Sensor sensor;
};

inline CiWorld ciWorld(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  synth::Scene sc = synth::makeScene("ci");
  auto defects = synth::generateDefects(sc, synth::defaultPlan("ci"), rng);
  synth::TrajectoryOptions to;
  auto poses = synth::makeTrajectory(sc, to, rng);
  return {synth::World(std::move(sc), std::move(defects), seed), std::move(poses),
          synth::makeSensor(synth::withPresetDefaults({}))};
}

// A vote view of frame k with a full-resolution mask and aligned depth (spans must outlive the view).
inline vote::View voteView(const synth::Sensor& sensor, const geom::Pose& pose, std::uint32_t k,
                           std::span<const std::uint16_t> mask, std::span<const float> depth) {
  vote::View v;
  v.camera = sensor.rgb;
  v.pose = pose;
  v.globalIndex = k;
  v.maskWidth = sensor.rgb.width;
  v.maskHeight = sensor.rgb.height;
  v.mask = mask;
  v.depthWidth = sensor.rgb.width;
  v.depthHeight = sensor.rgb.height;
  v.depth = depth;
  return v;
}

}  // namespace dm::test
