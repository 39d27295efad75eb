// GPU wrapper of project_vote (contract: shaders/iface/project_vote.h; twin: kernels-ref/project_vote.h).
// Points and tracks are uploaded once (setPoints); views come in batches (addBatch), each with its masks,
// depths and the culled task list, so a long sequence never has to fit at once; counts accumulate on the device
// and are read back once (counts()). When the counts of all points exceed one storage binding, points are
// dispatched in chunks, each with the tasks that fall in it (a task across a chunk border is split).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "engine/buffer.h"
#include "engine/pipeline.h"
#include "iface/project_vote.h"

namespace dm::engine {

class Context;

class ProjectVote {
 public:
  explicit ProjectVote(Context& ctx);
  void setPoints(std::span<const iface::vec4> points, std::span<const std::uint32_t> trackOffsets,
                 std::span<const std::uint32_t> trackViews);
  // Tasks' points are indices into the points of setPoints; their views index `views`.
  void addBatch(std::span<const iface::ViewRecord> views, std::span<const std::uint32_t> maskWords,
                std::span<const float> depths, std::span<const iface::VoteTask> tasks);
  std::vector<std::uint32_t> counts() const;  // N * PV_COUNTS
  double gpuNs() const { return gpuNs_; }     // all batches so far
  std::uint32_t localSize() const { return local_; }

 private:
  Context& ctx_;
  std::uint32_t local_;
  Pipeline pipeline_;
  std::uint64_t points_ = 0;
  std::vector<std::uint32_t> offsets_;  // the track offsets, for the tasks' tracked flags
  Buffer pointBuf_, offsetBuf_, trackBuf_, countBuf_;
  double gpuNs_ = 0;
};

// The tasks of each chunk of points, each chunk's list padded with empty tasks to a multiple of
// `padTo` tasks (so every list starts at an aligned binding offset in one buffer). Each task's `tracked` is
// set from the points' CSR track offsets: 0 where none of its points has a track (the offsets at its two
// ends are equal), so the kernel reads no offsets for it. Exposed for the tests.
struct TaskChunk {
  std::uint64_t firstPoint = 0, points = 0;  // the chunk
  std::uint64_t firstTask = 0, tasks = 0;    // its tasks in the packed list (tasks counts real ones only)
};
// Consecutive tasks of one view whose points follow on (a culled run split at the caller's task size) joined
// into tasks of up to `maxPoints` points; a longer task is kept whole. Lavapipe loads a work group's task and
// view record once per subgroup, a cost of the same order as a few hundred view-samples, so longer tasks pay it
// less often. Exposed for the tests.
std::vector<iface::VoteTask> mergeTasks(std::span<const iface::VoteTask> tasks, std::uint32_t maxPoints);
// The points per merged task for a batch of `samples` view-samples: up to 4096, but no fewer than about 1024
// tasks remain, so a small batch still spreads over a GPU's many work groups.
std::uint32_t mergedTaskPoints(std::uint64_t samples);

std::vector<iface::VoteTask> splitTasks(std::span<const iface::VoteTask> tasks, std::span<const struct Chunk> chunks,
                                        std::uint64_t padTo, std::span<const std::uint32_t> trackOffsets,
                                        std::vector<TaskChunk>& layout);

}  // namespace dm::engine
