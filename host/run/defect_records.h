// A defect's record from its cluster, its votes and the views it was measured in: the median of the views'
// figures (of the views that see it whole, where any does), for cracks also the length from its 3D points
// (which every view cutting the crack at its border leaves as the length), the resolution flag, and grades.
#pragma once
#include <map>
#include <vector>

#include "area_traces.h"
#include "cluster/instances.h"
#include "quantify/defect_record.h"
#include "quantify/crack_trace.h"
#include "quantify/crack_width.h"
#include "quantify/views.h"
#include "vote/vote.h"

namespace dm::run {

// The views that see a defect whole: not cut by the image border, and for an area defect holding at least two thirds
// of what a view cut at its border holds (which sees at least that much: a view that is not cut and yet holds far
// less has a piece of it in its mask, the detector having missed the rest there).
std::vector<quantify::MeasuredView> wholeViews(int cls, const std::vector<quantify::MeasuredView>& views);

// What was fused over every view of one defect, where it was (each may be null).
struct FusedOverViews {
  const quantify::FusedWidth* width = nullptr;  // a crack's width (its per-view figures go to those views' values)
  const quantify::WidthCalibration* calibration = nullptr;  // the run's width calibration, for the width's note
  const quantify::TraceLength* trace = nullptr;  // a crack's trace
  const AreaTrace* area = nullptr;               // an area defect's extent (area_traces.h)
};

// `views`: the chosen views, best first, with the measured ones in `measured` (by frame).
quantify::DefectRecord defectRecord(const cluster::Instance& instance, const vote::Labels& labels,
                                    const quantify::InstancePoints& points, const std::vector<quantify::ViewHits>& views,
                                    const std::map<int, quantify::MeasuredView>& measured, double voxelMm,
                                    const std::vector<quantify::GradeTable>& tables, const FusedOverViews& fused = {});

}  // namespace dm::run
