#include "project_vote.h"

#include <algorithm>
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
      pipeline_(ctx, {"project_vote",
                      project_vote_spirv,
                      {Access::Read, Access::Read, Access::Read, Access::Read, Access::Read, Access::Read,
                       Access::ReadWrite, Access::Read},
                      sizeof(ProjectVoteParams),
                      {{SPEC_LOCAL_SIZE_X, local_}}}) {}

void ProjectVote::setPoints(std::span<const vec4> points, std::span<const std::uint32_t> offsets,
                            std::span<const std::uint32_t> views) {
  if (offsets.size() != points.size() + 1)
    throw EngineError("project_vote: track offsets must have one entry more than points");
  if (!points.empty() && offsets.back() > views.size())
    throw EngineError("project_vote: track offsets overrun the track views");
  points_ = points.size();
  offsets_.assign(offsets.begin(), offsets.end());
  pointBuf_ = deviceBufferFrom(ctx_, points, "vote-points");
  offsetBuf_ = deviceBufferFrom(ctx_, offsets, "vote-track-offsets");
  trackBuf_ = deviceBufferFrom(ctx_, views, "vote-track-views");
  countBuf_ = Buffer(ctx_, std::max<VkDeviceSize>(points_ * PV_COUNTS * 4, 16), MemoryKind::Device, "vote-counts");
  Recorder rec(ctx_);
  rec.fill(countBuf_, 0);
  rec.submitAndWait();
  gpuNs_ = 0;
}

std::vector<VoteTask> mergeTasks(std::span<const VoteTask> tasks, std::uint32_t maxPoints) {
  std::vector<VoteTask> out;
  out.reserve(tasks.size());
  for (const VoteTask& t : tasks) {
    if (t.count == 0) continue;
    if (!out.empty()) {
      VoteTask& last = out.back();
      if (last.view == t.view && std::uint64_t(last.first) + last.count == t.first &&
          std::uint64_t(last.count) + t.count <= maxPoints) {
        last.count += t.count;
        continue;
      }
    }
    out.push_back(t);
  }
  return out;
}

std::uint32_t mergedTaskPoints(std::uint64_t samples) {
  return static_cast<std::uint32_t>(std::clamp<std::uint64_t>(samples / 1024, 1, 4096));
}

std::vector<VoteTask> splitTasks(std::span<const VoteTask> tasks, std::span<const Chunk> chunks, std::uint64_t padTo,
                                 std::span<const std::uint32_t> trackOffsets, std::vector<TaskChunk>& layout) {
  std::vector<VoteTask> out;
  layout.clear();
  for (const Chunk& c : chunks) {
    TaskChunk tc{c.first, c.count, out.size(), 0};
    const std::uint64_t end = c.first + c.count;
    for (const VoteTask& t : tasks) {
      const std::uint64_t a = std::max<std::uint64_t>(t.first, c.first),
                          b = std::min<std::uint64_t>(t.first + t.count, end);
      if (a >= b) continue;
      out.push_back({t.view, static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(b - a),
                     trackOffsets[a] != trackOffsets[b] ? 1u : 0u});
      ++tc.tasks;
    }
    while ((out.size() - tc.firstTask) % padTo) out.push_back({0, static_cast<std::uint32_t>(c.first), 0, 0});
    layout.push_back(tc);
  }
  return out;
}

void ProjectVote::addBatch(std::span<const ViewRecord> views, std::span<const std::uint32_t> masks,
                           std::span<const float> depths, std::span<const VoteTask> tasks) {
  if (!countBuf_) throw EngineError("project_vote: setPoints() first");
  for (const VoteTask& t : tasks)
    if (t.view >= views.size() || std::uint64_t(t.first) + t.count > points_)
      throw EngineError("project_vote: a task lies outside the batch's views or the points");
  if (views.empty() || points_ == 0 || tasks.empty()) return;
  const DeviceLimits& lim = ctx_.limits();
  const std::uint64_t align = lim.minStorageBufferOffsetAlignment;
  // Chunk starts: aligned offsets for points (16 B), offsets (4 B) and counts (44 B) bindings.
  std::uint64_t granule = 1;
  for (std::uint64_t bytes : {16ull, 4ull, 4ull * PV_COUNTS}) granule = lcm64(granule, align / std::gcd(align, bytes));
  std::uint64_t samples = 0;
  for (const VoteTask& t : tasks) samples += t.count;
  const std::vector<VoteTask> merged = mergeTasks(tasks, mergedTaskPoints(samples));
  std::vector<TaskChunk> layout;
  const std::vector<VoteTask> packed = splitTasks(merged, chunks(points_, 4ull * PV_COUNTS, granule, lim),
                                                  align / std::gcd(align, std::uint64_t(16)), offsets_, layout);
  Buffer viewBuf = deviceBufferFrom(ctx_, views, "vote-views");
  Buffer maskBuf = deviceBufferFrom(ctx_, masks, "vote-masks");
  Buffer depthBuf = deviceBufferFrom(ctx_, depths, "vote-depths");
  Buffer taskBuf = deviceBufferFrom(ctx_, std::span<const VoteTask>(packed), "vote-tasks");
  Recorder rec(ctx_, true);
  for (const TaskChunk& c : layout) {
    if (c.tasks == 0) continue;
    const GroupGrid g = groupGrid(c.tasks, lim);
    const ProjectVoteParams p{static_cast<std::uint32_t>(c.tasks), g.x, static_cast<std::uint32_t>(c.firstPoint), 0};
    rec.dispatch(pipeline_,
                 {{&pointBuf_, c.firstPoint * 16, c.points * 16},
                  {&offsetBuf_, c.firstPoint * 4, (c.points + 1) * 4},
                  {&trackBuf_},
                  {&viewBuf},
                  {&maskBuf},
                  {&depthBuf},
                  {&countBuf_, c.firstPoint * 4 * PV_COUNTS, c.points * 4 * PV_COUNTS},
                  {&taskBuf, c.firstTask * sizeof(VoteTask), c.tasks * sizeof(VoteTask)}},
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
