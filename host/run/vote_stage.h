// The vote stage of `run` (paper 000 §2.4): every posed frame's class raster and aligned depth, from its
// product, voted onto the cloud with project_vote in batches of frames (each view culled to the points its
// frustum meets, the counts kept on the backend), then the two thresholds. The counts are cached in
// OUT/stages/votes.bin under the key of the cloud, the poses, the frames and the depth-test options; the
// thresholds (tau1, tau2, min_views) are applied afresh every run.
#pragma once
#include <string>
#include <vector>

#include "densify_stage.h"
#include "frames_stage.h"
#include "reconstruct_stage.h"
#include "run_context.h"
#include "vote/vote.h"

namespace dm::run {

struct VoteResult {
  std::vector<vote::PointVotes> votes;
  vote::Labels labels;
  vote::VoteStats stats;  // of this run's voting (zero when resumed)
  std::size_t defectPoints = 0;
  std::string key;
  bool resumed = false;
};

VoteResult voteStage(const RunContext& ctx, const DatasetInput& input, const FrameSet& frames,
                     const Reconstruction& recon, const Cloud& cloud);

}  // namespace dm::run
