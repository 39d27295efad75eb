#include "region_classes.h"

#include <array>
#include <stdexcept>

#include "cluster/dbscan.h"
#include "core/classes.h"

namespace dm::vote {

namespace {
constexpr int kAnchorPoints = 5;  // points of the region's class decided on their own (DBSCAN's minPts)
// A plurality decides a region only with a lead over the runner-up of a quarter of the runner-up's votes (3
// views to 2, 5 to 4); two classes near even are a coin the detector tossed, and the region stays undecided.
constexpr double kPluralityLead = 1.25;
// ... and only where the leading class is what two views or more say of its points, on average over the region
// (the agreement of two views the few-view rule, few_views.h, asks for): a crack some views call lifting and
// others damage leads with one and a half views a point.
constexpr double kAgreeingViews = 2.0;

// The area class with strictly the most votes at one point, or -1 (a tie, or no area vote).
int strictLead(const PointVotes& v) {
  int best = -1;
  bool tie = false;
  for (int c = 0; c < kClassCount; ++c) {
    if (isLineClass(c) || v.perClass[c] == 0) continue;
    if (best < 0 || v.perClass[c] > v.perClass[best]) best = c, tie = false;
    else if (v.perClass[c] == v.perClass[best]) tie = true;
  }
  return tie ? -1 : best;
}
}  // namespace

RegionClassStats regionClasses(const std::vector<Eigen::Vector3f>& points, std::span<const PointVotes> votes,
                               Labels& labels, double eps, double tau1, double tau2, std::uint32_t minObservations,
                               bool plurality) {
  if (points.size() != votes.size() || labels.cls.size() != votes.size())
    throw std::invalid_argument("regionClasses: points, votes and labels differ in size");
  RegionClassStats st;
  // The candidates: past the first stage, voted mostly for area classes, not already a crack point.
  std::vector<std::uint32_t> idx;
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < votes.size(); ++i) {
    const PointVotes& v = votes[i];
    if (v.observations == 0 || v.observations < minObservations || v.anyDefect < tau1 * v.observations) continue;
    if (isLineClass(labels.cls[i])) continue;
    std::uint32_t area = 0, line = 0;
    for (int c = 0; c < kClassCount; ++c) (isLineClass(c) ? line : area) += v.perClass[c];
    if (area <= line) continue;
    idx.push_back(static_cast<std::uint32_t>(i));
    pts.push_back(points[i]);
  }
  if (pts.empty()) return st;
  const auto groups = cluster::dbscan(pts, {eps, 1});  // minPts 1: every candidate belongs to its connected group
  st.regions = groups.clusters;
  std::vector<std::array<double, kClassCount>> sums(groups.clusters);
  std::vector<std::array<int, kClassCount>> decided(groups.clusters), led(groups.clusters);
  std::vector<std::size_t> size(groups.clusters, 0);
  for (auto& s : sums) s.fill(0);
  for (auto& d : decided) d.fill(0);
  for (auto& d : led) d.fill(0);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const PointVotes& v = votes[idx[k]];
    ++size[groups.label[k]];
    for (int c = 0; c < kClassCount; ++c)
      if (!isLineClass(c)) sums[groups.label[k]][c] += v.perClass[c];
    if (labels.cls[idx[k]] >= 0) ++decided[groups.label[k]][labels.cls[idx[k]]];
    if (const int c = strictLead(v); c >= 0) ++led[groups.label[k]][c];
  }
  std::vector<int> regionClass(groups.clusters, -1);
  for (int g = 0; g < groups.clusters; ++g) {
    int best = -1, second = -1;
    double total = 0;
    for (int c = 0; c < kClassCount; ++c) {
      if (isLineClass(c)) continue;
      total += sums[g][c];
      if (best < 0 || sums[g][c] > sums[g][best]) second = best, best = c;
      else if (second < 0 || sums[g][c] > sums[g][second]) second = c;
    }
    if (best < 0 || total <= 0) continue;
    // A region its class's own points anchor: votes that no class wins anywhere in it are the detector's
    // scattered false positives, not a defect.
    if (sums[g][best] >= tau2 * total && decided[g][best] >= kAnchorPoints) {
      regionClass[g] = best;
      ++st.byMajority;
    } else if (plurality && led[g][best] >= kAnchorPoints && sums[g][best] >= kAgreeingViews * double(size[g]) &&
               sums[g][best] >= kPluralityLead * (second >= 0 ? sums[g][second] : 0.0)) {
      // No class holds tau2 of the votes: the views split the region among several look-alike classes. Where
      // one class clearly leads the rest, over the region and at enough of its points, the region is that
      // class (its records say how split the votes were: mean v_c below tau2).
      regionClass[g] = best;
      ++st.byPlurality;
    }
  }
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const int c = regionClass[groups.label[k]];
    if (c < 0) continue;
    const std::uint32_t i = idx[k];
    if (labels.cls[i] == c) continue;
    (labels.cls[i] < 0 ? st.recovered : st.relabelled) += 1;
    labels.cls[i] = c;
    labels.vc[i] = static_cast<float>(double(votes[i].perClass[c]) / votes[i].observations);
  }
  return st;
}

}  // namespace dm::vote
