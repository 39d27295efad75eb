// The cluster stage of `run` (paper 000 §2.5): the voted defect points grouped into defect instances by class
// (cluster/instances.h); the DBSCAN radius defaults to three voxels, so neighbours across a one-voxel gap join.
#pragma once
#include "cluster/instances.h"
#include "densify_stage.h"
#include "run_context.h"
#include "vote_stage.h"

namespace dm::run {

cluster::ClusterResult clusterStage(const RunContext& ctx, const Cloud& cloud, const VoteResult& votes);

}  // namespace dm::run
