// `defectmap run`: the stages of DESIGN.md in order, each a function in its own file that takes the earlier
// stages' typed results and returns its own: dataset (dataset_stage.h), frames (frames_stage.h), reconstruct,
// densify, vote, cluster, quantify, outputs. Each is timed; frames, reconstruct, densify and vote keep their
// results in OUT/stages/ for --resume under keys of what they read; run.json comes last.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "config.h"
#include "run_summary.h"

namespace dm::run {

RunSummary runPipeline(const RunConfig& config);

// The run folder may be used when it does not exist, is empty, or holds an earlier run (run.json or
// stages/); anything else is refused so a user's folder is never overwritten.
void checkRunFolder(const std::filesystem::path& out);

}  // namespace dm::run
