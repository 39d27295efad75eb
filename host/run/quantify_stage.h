// The quantify stage of `run` (paper 000 §2.6): per defect the views whose class raster its points hit most,
// its region in each (the mask components its points hit, shared by ownership with the other defects measured
// there), the crack or area measured in the `measure_views` best views from their products, the record with
// the median over those views, and the grades. Streams the frames: the class rasters once to count the hits,
// then the full products of the frames that measure something, one at a time (its defects measured in
// parallel).
#pragma once
#include <map>
#include <vector>

#include "cluster/instances.h"
#include "densify_stage.h"
#include "frames_stage.h"
#include "quantify/defect_record.h"
#include "quantify/mask_margin.h"
#include "reconstruct_stage.h"
#include "run_context.h"
#include "vote_stage.h"

namespace dm::run {

struct Quantified {
  std::vector<quantify::DefectRecord> records;       // one per cluster instance, in its order
  std::map<int, std::vector<unsigned char>> crops;   // defect id -> the representative view's crop (JPEG)
  std::vector<quantify::GradeTable> tables;          // the standards graded by
  cluster::ClusterResult clusters;                   // the instances measured: the cluster stage's, with the pieces
                                                     // of a crack whose traces meet joined into one
  quantify::MaskMargin maskMargin;                   // the detector's mask margin measured on the run's images
};

Quantified quantifyStage(const RunContext& ctx, const FrameSet& frames, const Reconstruction& recon, const Cloud& cloud,
                         const VoteResult& votes, const cluster::ClusterResult& clustered);

}  // namespace dm::run
