#include "vote_stage.h"

#include <spdlog/spdlog.h>

#include <sstream>

#include "progress.h"
#include "stage_cache.h"
#include "vote/few_views.h"
#include "vote/region_classes.h"

namespace dm::run {

namespace {

std::string keyOf(const RunConfig& c, const FrameSet& frames, const Reconstruction& recon, const Cloud& cloud) {
  std::ostringstream s;
  s.precision(17);
  s << "votes2\n" << cloud.key << '\n' << recon.key << '\n' << c.vote.depthTolAbs << ' ' << c.vote.depthTolRel << '\n';
  for (int i : recon.used()) s << frames.frames[i].key << '\n';
  return hashKey(s.str());
}

std::vector<vote::PointVotes> count(const RunContext& ctx, const DatasetInput& in, const FrameSet& frames,
                                    const Reconstruction& recon, const Cloud& cloud, vote::VoteStats& stats) {
  const RunConfig& cfg = ctx.config;
  std::vector<iface::vec4> pts(cloud.cloud.points.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto& p = cloud.cloud.points[i];
    pts[i] = {p.x(), p.y(), p.z(), 1};
  }
  vote::Voter voter(ctx.backend, pts, cloud.trackOffsets, cloud.trackFrames, cfg.vote);
  const auto used = recon.used();
  const unsigned raster = cfg.maskScale == 1.0 ? kClasses : kVoteClasses;
  Progress bar("vote", used.size());
  for (std::size_t b0 = 0; b0 < used.size(); b0 += cfg.frameBatch) {
    const std::size_t b1 = std::min(used.size(), b0 + cfg.frameBatch);
    std::vector<FrameProduct> products;
    for (std::size_t k = b0; k < b1; ++k) products.push_back(frames.load(used[k], raster | kDepth));
    std::vector<vote::View> views;
    for (std::size_t k = b0; k < b1; ++k) {
      const FrameProduct& p = products[k - b0];
      const cv::Mat& r = p.voteRaster();
      vote::View v;
      v.camera = in.dataset.rgb;
      v.pose = *recon.poses[used[k]];
      v.globalIndex = static_cast<std::uint32_t>(used[k]);
      v.maskWidth = r.cols;
      v.maskHeight = r.rows;
      v.mask = std::span<const std::uint16_t>(r.ptr<std::uint16_t>(), r.total());
      v.depthWidth = p.width;
      v.depthHeight = p.height;
      v.depth = p.depth;
      views.push_back(v);
    }
    voter.add(views);
    bar.tick(views.size());
  }
  stats = voter.stats();
  return voter.counts();
}

}  // namespace

VoteResult voteStage(const RunContext& ctx, const DatasetInput& in, const FrameSet& frames, const Reconstruction& recon,
                     const Cloud& cloud) {
  const RunConfig& cfg = ctx.config;
  cfg.vote.check();
  if (cfg.frameBatch < 1) throw std::invalid_argument("vote.frame_batch must be >= 1");
  VoteResult r;
  r.key = keyOf(cfg, frames, recon, cloud);
  const auto file = ctx.stages / "votes.bin";
  if (cfg.resume)
    if (auto b = BlobReader::open(file, r.key)) r.resumed = b->get(r.votes) && r.votes.size() == cloud.cloud.points.size();
  if (!r.resumed) {
    // No detection in any frame is a result (a clean structure, or a model that found nothing), not an error.
    if (frames.maskInstances() == 0)
      spdlog::warn("{}: no detections at all in any frame: the run will report no defects", in.dataset.file.string());
    r.votes = count(ctx, in, frames, recon, cloud, r.stats);
    BlobWriter w;
    w.put(r.votes);
    w.write(file, r.key);
    spdlog::info("vote: {} views in {} batches, {:.1f} view-samples per point ({} cells of {:.0f} mm)", r.stats.views,
                 r.stats.batches, double(r.stats.viewSamples) / std::max<std::size_t>(1, r.votes.size()), r.stats.cells,
                 r.stats.cellMm);
  }
  r.labels = vote::twoStage(r.votes, cfg.vote.tau1, cfg.vote.tau2, cfg.vote.minViews);
  if (cfg.vote.regionClasses) {
    // Three voxels: neighbours across a one-voxel gap, as the clustering takes them.
    const auto rc = vote::regionClasses(cloud.cloud.points, r.votes, r.labels, 3.0 * cfg.densifyOptions.voxelMm,
                                        cfg.vote.tau1, cfg.vote.tau2, cfg.vote.minViews, cfg.vote.regionPlurality);
    spdlog::info("vote: area classes by region: {} regions ({} decided by a majority, {} by a plurality), {} points "
                 "given their region's class, {} undecided points recovered", rc.regions, rc.byMajority, rc.byPlurality,
                 rc.relabelled, rc.recovered);
  }
  if (cfg.vote.unanimousViews >= 2 && cfg.vote.unanimousViews < cfg.vote.minViews) {
    const auto fv = vote::fewViewDefects(cloud.cloud.points, r.votes, r.labels, cfg.vote.unanimousViews, cfg.vote.minViews,
                                         3.0 * cfg.densifyOptions.voxelMm);
    spdlog::info("vote: {} points seen by {} to {} views that all detected them with one class, {} of them away from the "
                 "vote's defect points and made defect points", fv.unanimous, cfg.vote.unanimousViews, cfg.vote.minViews - 1, fv.kept);
  }
  for (int c : r.labels.cls) r.defectPoints += c >= 0;
  spdlog::info("vote: {} of {} points are defect points", r.defectPoints, r.votes.size());
  return r;
}

}  // namespace dm::run
