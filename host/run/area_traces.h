// An area defect's extent fused over every view that detected it, for the defects no measured view holds whole (a
// spalling or a lifting larger than what one view sees at the standoff): each view's region of it (the mask
// components its points hit, split with the other defects of its class seen there by the nearest point,
// quantify::wholeRegions) laid on its plane as cells (quantify::CrackTrace: the raster and the vote a crack's trace
// uses), a cell the defect's where at least half of the views that detected it and see that cell have it. The vote
// keeps a 3D point only where half the views that see it detected it, so a large defect's points can cover a
// fraction of it; the views' regions, laid on the surface, cover what each saw.
#pragma once
#include <optional>
#include <vector>

#include "cluster/instances.h"
#include "frames_stage.h"
#include "quantify/views.h"
#include "reconstruct_stage.h"

namespace dm::run {

struct AreaTrace {
  double areaMm2 = 0;  // the kept cells' area on the plane, times the share of the masks the boundaries kept
  double cellMm = 0;   // the raster's cell edge
  int views = 0;       // views that laid a part
  double openShare = 0;  // of its outline, the share no view that laid a part saw past (CrackTrace::unseenOutline)
};

// What is wanted of one instance: `sizeMm2` a rough size (the largest area a view measured), which sets the cell (a
// pixel's footprint, at least sqrt(size) / 250: a quarter of a per cent of the area round its outline); `keep` the
// share of its mask its measured views' boundaries from the image kept (a model's mask is a few pixels wide of the
// defect all round; the views laid here are masks), which scales the kept cells' area.
struct AreaWanted {
  double sizeMm2 = 0, keep = 1;
};
// Per instance (cluster order), the fused extent of those `wanted`; `hits`: per instance, the views its points land
// on a mask of its class in.
std::vector<std::optional<AreaTrace>> areaTraces(const FrameSet& frames, const Reconstruction& recon,
                                                 const cluster::ClusterResult& clusters,
                                                 const std::vector<quantify::InstancePoints>& inst,
                                                 const std::vector<std::vector<quantify::ViewHits>>& hits,
                                                 const std::vector<std::optional<AreaWanted>>& wanted);

}  // namespace dm::run
