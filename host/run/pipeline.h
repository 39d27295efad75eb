// `defectmap run`: the stages of DESIGN.md in order, each a function in its own file that takes the earlier
// stages' typed results and returns its own: dataset (dataset_stage.h), frames (frames_stage.h), reconstruct,
// densify, vote, cluster, quantify, outputs. Each is timed; frames, reconstruct, densify and vote keep their
// results in OUT/stages/ for --resume under keys of what they read. run.json says "running" from the start
// (run_status.h), "failed" with the error when a stage throws, and holds the whole record when the run ends.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "config.h"
#include "run_status.h"
#include "run_summary.h"

namespace dm::run {

RunSummary runPipeline(const RunConfig& config);

}  // namespace dm::run
