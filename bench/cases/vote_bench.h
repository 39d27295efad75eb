// The voting benchmark: project_vote over many views in batches (GPU and reference), its own table.
#pragma once
#include <cstddef>
#include <vector>

namespace dm::engine {
class Context;
}

namespace dm::bench {

// The points' order in memory: the voting grid's (what the pipeline uploads) or random.
enum class VoteOrder { Grid, Random };

struct VoteRow {
  std::size_t points = 0, views = 0;
  int batches = 0;
  VoteOrder order = VoteOrder::Grid;
  double gpuMs = 0, wallMs = 0, refMs = 0;  // ref 0 when skipped
  double bytes = 0;                         // masks and depths read per point-view sample... (see cpp)
  bool verified = false;
};

// `withRef`: also time the reference (slow at the largest size).
std::vector<VoteRow> runVoteBench(engine::Context& ctx, const std::vector<std::pair<std::size_t, std::size_t>>& sizes,
                                  bool withRef, VoteOrder order);

}  // namespace dm::bench
