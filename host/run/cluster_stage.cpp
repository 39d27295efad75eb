#include "cluster_stage.h"

#include <spdlog/spdlog.h>

#include "cluster/area_fragments.h"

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
    int fragments = 0;
    r = cluster::joinAreaFragments(r, cloud.cloud.points, ctx.config.densifyOptions.voxelMm, &fragments);
    if (fragments > 0) spdlog::info("cluster: {} area fragments joined to the defect of their class they lie on", fragments);
  }
  const cluster::MinSize& m = ctx.config.minSize;
  m.check();
  const int small = cluster::dropBelowMinSize(r, cloud.cloud.points, ctx.config.densifyOptions.voxelMm, m);
  spdlog::info("cluster: {} defects ({} below the minimum size, {:g} mm of crack or {:g} mm² of area, left out)",
               r.instances.size(), small, m.crackLengthMm, m.areaMm2);
  return r;
}

}  // namespace dm::run
