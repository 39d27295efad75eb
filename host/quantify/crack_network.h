// A network of touching crack traces (a crack and its branch, a crossing, a T) measured as one: the members' kept
// cells laid on one raster, skeletonized, split into strokes through the junctions (crack_strokes.h), and each
// stroke measured for the member whose points explain it. CrackTrace::measure is the network of one.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "crack_trace.h"

namespace dm::quantify {

// One crack of a network of touching traces (a crack and its branch, a crossing, a T: after their shared cells are
// settled each trace holds its part of the network).
struct NetworkMember {
  const CrackTrace* trace = nullptr;
  const std::vector<Eigen::Vector3f>* own = nullptr;  // the crack's points (world mm); none: a lone trace is measured whole
  const std::vector<TraceCell>* kept = nullptr;  // the trace's keptCells at the network's tau where found already
};
// A stroke no member was measured for that a member's points lie along (at least 30 % of it): another crack the
// clustering gave that member (its branch, a crack crossing it, its T's bar).
// Or, with `joins` >= 0, a member's points along a stroke another member was given (at least 30 % of it, away from
// the junctions): that crack's points the clustering gave this member with its branch; they join that member
// (`length` empty: the stroke is measured for it already).
struct NetworkSplit {
  int member = -1;
  std::vector<std::size_t> points;  // indices into the member's `own` of its points along the stroke
  TraceLength length;
  int joins = -1;
};
struct NetworkLengths {
  std::vector<TraceLength> lengths;  // per member; length 0 for a member given no stroke
  std::vector<int> partOf;           // per member given no stroke: the member whose strokes its points lie along most, else -1
  std::vector<NetworkSplit> splits;
};
// The members' cells kept by the vote (at least `tau` of the views that see them), laid on one raster (the first
// member's plane, the finest member's cell), skeletonized, split into strokes through the junctions by straightest
// continuation (crack_strokes.h), and each stroke measured for the member whose points explain it (assignStrokes):
// however the clustering split a crack and its branch at their junction, the crack is measured through it and the
// branch from it. Every length is 0 where the network's raster would pass 64 M cells.
NetworkLengths measureNetwork(const std::vector<NetworkMember>& members, double tau = 0.5);

}  // namespace dm::quantify
