#include "cluster_stage.h"

#include <spdlog/spdlog.h>

namespace dm::run {

cluster::ClusterResult clusterStage(const RunContext& ctx, const Cloud& cloud, const VoteResult& votes) {
  cluster::ClusterOptions o = ctx.config.cluster;
  o.check();
  cluster::ClusterResult r;
  if (votes.defectPoints == 0) {
    r.instanceOf.assign(cloud.cloud.points.size(), -1);
  } else {
    if (o.eps <= 0) o.eps = 3.0 * ctx.config.densifyOptions.voxelMm;  // three voxels: neighbours across a one-voxel gap
    r = cluster::clusterDefects(cloud.cloud.points, votes.labels.cls, o);
  }
  spdlog::info("cluster: {} defects", r.instances.size());
  return r;
}

}  // namespace dm::run
