// `defectmap run`: the stages of DESIGN.md in order (dataset, reconstruct, scale maps + densify, masks +
// vote, cluster, quantify, outputs), streaming frames, each stage timed, the expensive stage results kept in
// OUT/stages/ for --resume, every output written atomically.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "config.h"
#include "quantify/defect_record.h"

namespace dm::run {

struct StageTime {
  std::string name;
  double seconds = 0;
  bool resumed = false;
};

struct RunSummary {
  std::filesystem::path out;
  std::vector<StageTime> stages;
  std::size_t defects = 0, points = 0, defectPoints = 0;
  int framesUsed = 0;
  std::string device;
};

RunSummary runPipeline(const RunConfig& config);

// The run folder may be used when it does not exist, is empty, or holds an earlier run (run.json or
// stages/); anything else is refused so a user's folder is never overwritten.
void checkRunFolder(const std::filesystem::path& out);

}  // namespace dm::run
