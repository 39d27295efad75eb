// Area classes decided by the votes of the whole region, not point by point (the paper's second stage is per
// point). A detector confuses look-alike area classes within one defect (spalling and rebar exposure, leak and
// efflorescence) from view to view; point by point that splits one defect into pieces of two classes, or
// leaves points that no class wins (tau2) out altogether. Here the points that pass the first stage and whose
// votes are mostly for area classes are grouped by adjacency (within `eps`), and each group's class is the one
// with the most votes over all its points, when that class holds at least tau2 of them and at least five of
// the group's points were given it on their own (a group of points no class wins anywhere is the detector's
// scattered false positives, not a defect); every point of the group then takes it. Cracks keep their per-point
// classes. Two different area defects that touch become one region of one class: their boundary is not in the
// votes. Where no class holds tau2 of a region's votes (the views split it among three look-alike classes), a
// class that leads the runner-up by a quarter, over the region and at five or more of its points, and that two
// views or more give its points on average, decides it (`plurality`); a near tie leaves the region undecided.
#pragma once
#include <Eigen/Core>
#include <span>
#include <vector>

#include "vote.h"

namespace dm::vote {

struct RegionClassStats {
  int regions = 0;         // groups of area points
  std::size_t relabelled = 0;  // points given their region's class instead of their own
  std::size_t recovered = 0;   // points no class won alone, given their region's
  int byMajority = 0;          // regions whose class holds tau2 of their votes
  int byPlurality = 0;         // regions no class holds tau2 of, decided by a clear lead (plurality)
};

RegionClassStats regionClasses(const std::vector<Eigen::Vector3f>& points, std::span<const PointVotes> votes,
                               Labels& labels, double eps, double tau1, double tau2, std::uint32_t minObservations,
                               bool plurality = true);

}  // namespace dm::vote
