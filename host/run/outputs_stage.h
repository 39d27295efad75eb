// The outputs stage of `run`: the run folder's results (DESIGN.md "The run folder"), each written under a
// temporary name and renamed when complete: defects.json, points.ply, the inspection map (PNG and SVG),
// defects.ifc, sparse/ (the poses used) and report.html.
#pragma once
#include <string>

#include "cluster/instances.h"
#include "dataset_stage.h"
#include "densify_stage.h"
#include "quantify_stage.h"
#include "reconstruct_stage.h"
#include "run_context.h"
#include "vote_stage.h"

namespace dm::run {

struct OutputFacts {
  int framesUsed = 0;
  std::string device;
};

void writeOutputs(const RunContext& ctx, const DatasetInput& input, const Reconstruction& recon, const Cloud& cloud,
                  const VoteResult& votes, const cluster::ClusterResult& clusters, Quantified& quantified,
                  const OutputFacts& facts);

}  // namespace dm::run
