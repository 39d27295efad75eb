// A crack network's skeleton as strokes, and which crack each stroke is measured for (issue 16). A network is one
// crack's trace, or the touching traces of a crack and its branch, a crossing, a T: the clustering splits their
// points at a junction by direction, and a branch 20-40 degrees off its crack often takes half of the crack with it.
// At each junction the arms are paired by straightest continuation (the pair nearest a straight line first), so the
// crack runs straight through and its branch ends there, however the points were split; a stroke is a run of chains
// joined by such pairs. Each stroke then goes to the crack whose points explain it best.
#pragma once
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "skeleton.h"

namespace dm::quantify {

// A chain's direction at one end, pointing into the chain, over about `span` pixels from `skip` pixels in (unit; zero
// for one pixel).
cv::Point2d directionInto(const std::vector<cv::Point>& px, bool atStart, int span, int skip = 0);

struct Strokes {
  int count = 0;
  std::vector<int> strokeOf;                   // per chain: its stroke; -1 for a chain inside a junction
  std::vector<double> throughCells;            // per stroke: the steps across junctions between its paired arms
  std::vector<double> branchCells;             // per stroke: from its forks on to the junctions it leaves its crack at
  std::vector<std::vector<int>> endJunctions;      // per stroke: the junctions where it ends (an arm left unpaired)
  std::vector<std::vector<int>> throughJunctions;  // per stroke: the junctions it passes through (two arms paired)
  std::vector<int> junctionOf;                 // per node: its junction (nodes joined by chains inside one)
  std::vector<std::array<bool, 2>> endAtJunction;  // per chain: whether its first and last pixel meet a junction of 3+ arms
};

// `span`: the longest chain from a junction that can lie inside it, twice that between two junctions (a junction
// thins into a few nodes joined by such chains, a crossing into two). An arm's direction is the chord from `span`
// pixels out (where the thinning no longer bends the skeleton toward the junction) to `reach` pixels beyond that (at
// least 2 `span`): long enough that a crack's wiggle near the junction does not decide which arm continues it. At a
// junction of three or more arms, arms are paired while they continue each other within `maxTurnDeg`; a junction of
// two (a spur pruned away) is a bend, paired whatever its angle.
//
// With `dist` (the band's distance transform), an arm left unpaired at a junction whose other arms pair (a branch
// leaving its crack) is carried on to where its band leaves the crack's (`branchCells`): at a shallow angle the two
// masks run as one band for a while and the thinning forks only where they part, short of the junction.
Strokes strokesOf(const Skeleton& sk, int span, int reach = 0, double maxTurnDeg = 45, const cv::Mat* dist = nullptr);

// Which crack (row of `covered`) each stroke is measured for, -1 for none. `covered[i][s]`: how much of stroke s
// (in bins, of `bins[s]`) crack i's points lie along; a crack may claim a stroke it covers at least `minShare` of.
// First one stroke per crack, the assignment that explains the most of the cracks' points (so a crack's branch that
// took half of the crack's points goes to the branch, and the crack to the other instance); then the strokes left to
// the crack that covers each most (its pieces across a gap, the arms of a fork it ends in), unless it meets that
// crack's strokes at a junction one of them passes through (a branch, a crossing crack, a T's bar: another crack,
// which measureNetwork splits off); then a crack given none takes the free stroke it covers most.
std::vector<int> assignStrokes(const Strokes& s, const std::vector<std::vector<int>>& covered, const std::vector<int>& bins,
                               double minShare = 0.3);

}  // namespace dm::quantify
