#include "project_vote.h"

#include <numeric>

#include "engine/context.h"
#include "engine/error.h"
#include "engine/grid.h"
#include "engine/recorder.h"
#include "project_vote.spv.h"

namespace dm::engine {

using namespace dm::iface;

ProjectVote::ProjectVote(Context& ctx)
    : ctx_(ctx),
      local_(pickLocalSize(ctx.limits(), PV_LOCAL_SIZE_DEFAULT, 0)),
      pipeline_(
          ctx, {"project_vote",
                project_vote_spirv,
                {Access::Read, Access::Read, Access::Read, Access::Read, Access::Read, Access::Read, Access::ReadWrite},
                sizeof(ProjectVoteParams),
                {{SPEC_LOCAL_SIZE_X, local_}}}) {}

void ProjectVote::setPoints(std::span<const vec4> points, std::span<const std::uint32_t> offsets,
                            std::span<const std::uint32_t> views) {
  if (offsets.size() != points.size() + 1)
    throw EngineError("project_vote: track offsets must have one entry more than points");
  if (!points.empty() && offsets.back() > views.size())
    throw EngineError("project_vote: track offsets overrun the track views");
  points_ = points.size();
  pointBuf_ = deviceBufferFrom(ctx_, points, "vote-points");
  offsetBuf_ = deviceBufferFrom(ctx_, offsets, "vote-track-offsets");
  trackBuf_ = deviceBufferFrom(ctx_, views, "vote-track-views");
  countBuf_ = Buffer(ctx_, std::max<VkDeviceSize>(points_ * PV_COUNTS * 4, 16), MemoryKind::Device, "vote-counts");
  Recorder rec(ctx_);
  rec.fill(countBuf_, 0);
  rec.submitAndWait();
  gpuNs_ = 0;
}

void ProjectVote::addBatch(std::span<const ViewRecord> views, std::span<const std::uint32_t> masks,
                           std::span<const float> depths) {
  if (!countBuf_) throw EngineError("project_vote: setPoints() first");
  if (views.empty() || points_ == 0) return;
  Buffer viewBuf = deviceBufferFrom(ctx_, views, "vote-views");
  Buffer maskBuf = deviceBufferFrom(ctx_, masks, "vote-masks");
  Buffer depthBuf = deviceBufferFrom(ctx_, depths, "vote-depths");
  const DeviceLimits& lim = ctx_.limits();
  const std::uint64_t align = lim.minStorageBufferOffsetAlignment;
  // Chunk starts: aligned offsets for points (16 B), offsets (4 B) and counts (44 B) bindings.
  std::uint64_t granule = local_;
  for (std::uint64_t bytes : {16ull, 4ull, 4ull * PV_COUNTS}) granule = lcm64(granule, align / std::gcd(align, bytes));
  Recorder rec(ctx_, true);
  for (const Chunk& c : chunks(points_, 4ull * PV_COUNTS, granule, lim)) {
    const GroupGrid g = groupGrid((c.count + local_ - 1) / local_, lim);
    const ProjectVoteParams p{static_cast<std::uint32_t>(c.count), static_cast<std::uint32_t>(views.size()), g.x, 0};
    rec.dispatch(pipeline_,
                 {{&pointBuf_, c.first * 16, c.count * 16},
                  {&offsetBuf_, c.first * 4, (c.count + 1) * 4},
                  {&trackBuf_},
                  {&viewBuf},
                  {&maskBuf},
                  {&depthBuf},
                  {&countBuf_, c.first * 4 * PV_COUNTS, c.count * 4 * PV_COUNTS}},
                 p, g);
  }
  rec.submitAndWait();
  gpuNs_ += rec.gpuNs();
}

std::vector<std::uint32_t> ProjectVote::counts() const {
  std::vector<std::uint32_t> out(points_ * PV_COUNTS);
  if (!out.empty()) download(ctx_, countBuf_, out.data(), out.size() * 4);
  return out;
}

}  // namespace dm::engine
