// Pieces of one area defect, told apart from two defects by the views that detected them (issue 16). The vote
// keeps a point where half the views that see it detected it, so of a defect most views miss (a lifting detected
// in 2 of the 9 frames that hold it) it keeps only the points fewer views see, in pieces, and DBSCAN makes each
// piece an instance. They are alike in size, so neither is the other's fragment (cluster/area_fragments.h), but a
// view that detected them holds them in one region of its mask. Two instances of an area class are one defect
// when at least `minTogether` views hold them in one connected component of the class's mask and no view holds
// them in two; a view counts for a pair when it detected both (most of each one's points land in one component).
// Two defects whose masks touch in every view that detected them become one; what the masks do not part, the
// votes do not part either (vote/region_classes.h).
#pragma once
#include <cstddef>
#include <map>
#include <utility>
#include <vector>

namespace dm::quantify {

class AreaPieces {
 public:
  explicit AreaPieces(std::size_t instances) : n_(instances) {}
  // One view's instances of one class (indices) and each one's main component there (views.h: mainComponents;
  // 0: not detected whole enough there, left out).
  void addView(const std::vector<int>& members, const std::vector<int>& components);
  // Every instance in one group (singletons too, each group ascending, groups by their first member), pieces
  // joined transitively; empty when nothing joins.
  std::vector<std::vector<int>> groups(int minTogether = 2) const;

  struct Pair {
    int together = 0, apart = 0;  // views holding the two in one component, in two
  };
  const std::map<std::pair<int, int>, Pair>& pairs() const { return pairs_; }

 private:
  std::size_t n_;
  std::map<std::pair<int, int>, Pair> pairs_;
};

}  // namespace dm::quantify
