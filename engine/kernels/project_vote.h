// GPU wrapper of project_vote (contract: shaders/iface/project_vote.h; twin: kernels-ref/project_vote.h).
// Points and tracks are uploaded once; views come in batches (addBatch), each with its masks and depths, so
// a long sequence never has to fit at once; counts accumulate on the device. Points are dispatched in chunks
// whose counts fit one storage binding.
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
  void addBatch(std::span<const iface::ViewRecord> views, std::span<const std::uint32_t> maskWords,
                std::span<const float> depths);
  std::vector<std::uint32_t> counts() const;  // N * PV_COUNTS
  double gpuNs() const { return gpuNs_; }     // all batches so far

 private:
  Context& ctx_;
  std::uint32_t local_;
  Pipeline pipeline_;
  std::uint64_t points_ = 0;
  Buffer pointBuf_, offsetBuf_, trackBuf_, countBuf_;
  double gpuNs_ = 0;
};

}  // namespace dm::engine
