// Every crack's trace on its surface fused over every view that detected it (quantify/crack_trace.h), for the
// quantify stage: laid from the views its points land in, grown into the views that detected it beyond them, the
// cells two cracks claim settled, measured; and the pieces of one crack whose traces meet joined.
#pragma once
#include <optional>
#include <vector>

#include "cluster/instances.h"
#include "frames_stage.h"
#include "quantify/crack_trace.h"
#include "quantify/views.h"
#include "reconstruct_stage.h"

namespace dm::run {

// A new trace for an instance seen in the views `hits`: on its plane (quantify::tracePlane, turned toward those
// views' cameras), its cell a pixel's footprint there (the views' median) but at least `minCellMm`.
quantify::CrackTrace newTrace(const FrameSet& frames, const Reconstruction& recon, const cluster::Instance& instance,
                              const std::vector<quantify::ViewHits>& hits, double minCellMm);

// One frame's part of the instances `add` (ascending indices) detected there, laid in their traces: the mask
// components `seeds[i]` hit, a component two of `present` (the instances seen there, `add` among them) hit split by
// the nearest seed (quantify::wholeRegions), whole (not only near the seeds, as a measured view's). The seeds are an
// instance's points, and a crack's trace where the view is looked in for what it detected beyond them.
void layFrame(const FrameSet& frames, int frame, const geom::Pose& pose, const FrameProduct& p,
              const std::vector<quantify::InstancePoints>& seeds, const std::vector<int>& present,
              const std::vector<int>& add, std::vector<std::optional<quantify::CrackTrace>>& traces);

// Per instance (cluster order): its trace's length, for cracks detected in some view (`hits`: per instance, the
// views its points land on a mask of its class in); and for an instance given no stroke of the network it is part
// of (quantify::measureNetwork), the instance whose stroke its points lie along, else -1.
// `splits`: the other cracks an instance's points lie along (quantify::NetworkSplit) at least `minLengthMm` long,
// to be split off.
struct CrackSplit {
  int instance = -1;
  std::vector<std::size_t> points;  // indices into the instance's points
  quantify::TraceLength length;
  int joins = -1;  // the instance whose stroke these points lie along, which they join; -1: a crack of their own
};
struct CrackTraces {
  std::vector<std::optional<quantify::TraceLength>> lengths;
  std::vector<int> partOf;
  std::vector<CrackSplit> splits;
};
CrackTraces crackTraces(const FrameSet& frames, const Reconstruction& recon, const cluster::ClusterResult& clusters,
                        const std::vector<quantify::InstancePoints>& inst,
                        const std::vector<std::vector<quantify::ViewHits>>& hits, double minLengthMm);

// The instances regrouped where cracks' traces join (quantify::tracesJoin) or one is part of another's stroke,
// transitively, each group with its joined trace; `groups` empty when nothing joins.
struct Joined {
  std::vector<std::vector<int>> groups;
  std::vector<std::optional<quantify::TraceLength>> traces;
};
Joined joinPieces(const cluster::ClusterResult& clusters, const CrackTraces& traced);

}  // namespace dm::run
