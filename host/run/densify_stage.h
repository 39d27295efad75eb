// The densify stage of `run`: the point cloud the vote runs on. From depth (the default): every posed frame's
// aligned depth, from its product, back-projected and fused in a voxel grid with its colour (sfm/densify.h);
// these points have no tracks. Without densification: the reconstruction's sparse points with their tracks.
// Cached in OUT/stages/cloud.bin under the key of the poses, the frames and the options.
#pragma once
#include <string>
#include <vector>

#include "frames_stage.h"
#include "reconstruct_stage.h"
#include "run_context.h"
#include "sfm/densify.h"

namespace dm::run {

struct Cloud {
  sfm::DenseCloud cloud;
  std::vector<std::uint32_t> trackOffsets, trackFrames;  // CSR, empty when the points have no tracks
  std::string key;
  bool resumed = false;
};

Cloud densify(const RunContext& ctx, const FrameSet& frames, const Reconstruction& recon);

}  // namespace dm::run
