// Defects that only two views see (a corner of the sequence, a defect behind an edge): the vote's floor
// (`min_views`, 3) leaves every point seen by fewer views out, because with two views a single detection already
// makes v_d = 0.5 = tau1. What two views agree on is different: both detected the point, with one class. Such a
// point (seen by at least `minViews` views and fewer than the floor, every one of them detecting it with the same
// one class) becomes a defect point of that class, unless a defect point the vote kept lies within `eps` of it:
// there it would only move the edge of a defect that more views measured (the edge of its frusta), and that
// defect's extent stays what those views voted.
#pragma once
#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

#include "vote.h"

namespace dm::vote {

struct FewViewStats {
  std::size_t unanimous = 0;  // points seen by too few views for the vote whose views all agree
  std::size_t kept = 0;       // of those, the ones made defect points (no voted defect point within eps)
};

// `labels`: the vote's (twoStage, regionClasses), extended in place. `minViews` >= 2, below `floor` (the vote's
// min_views); nothing is done when minViews >= floor.
FewViewStats fewViewDefects(const std::vector<Eigen::Vector3f>& points, std::span<const PointVotes> votes, Labels& labels,
                            std::uint32_t minViews, std::uint32_t floor, double eps);

}  // namespace dm::vote
