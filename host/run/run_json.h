// run.json: what a run was (options, versions, device, frames used and left out, the reconstruction's report,
// the vote's work, time and peak memory per stage), written last.
#pragma once
#include <string>

#include "core/backend.h"
#include "dataset_stage.h"
#include "run_summary.h"
#include "reconstruct_stage.h"
#include "vote_stage.h"

namespace dm::run {

void writeRunJson(const RunConfig& cfg, const DatasetInput& input, const Reconstruction& recon, const VoteResult& votes,
                  const Backend& backend, const RunSummary& summary, double seconds);

// Peak resident memory of this process so far (MB).
double peakRssMb();

}  // namespace dm::run
