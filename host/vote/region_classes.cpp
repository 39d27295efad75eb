#include "region_classes.h"

#include <array>
#include <stdexcept>

#include "cluster/dbscan.h"
#include "core/classes.h"

namespace dm::vote {

namespace {
constexpr int kAnchorPoints = 5;  // points of the region's class decided on their own (DBSCAN's minPts)
}  // namespace

RegionClassStats regionClasses(const std::vector<Eigen::Vector3f>& points, std::span<const PointVotes> votes,
                               Labels& labels, double eps, double tau1, double tau2, std::uint32_t minObservations) {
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
  std::vector<std::array<int, kClassCount>> decided(groups.clusters);
  for (auto& s : sums) s.fill(0);
  for (auto& d : decided) d.fill(0);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    for (int c = 0; c < kClassCount; ++c)
      if (!isLineClass(c)) sums[groups.label[k]][c] += votes[idx[k]].perClass[c];
    if (labels.cls[idx[k]] >= 0) ++decided[groups.label[k]][labels.cls[idx[k]]];
  }
  std::vector<int> regionClass(groups.clusters, -1);
  for (int g = 0; g < groups.clusters; ++g) {
    int best = -1;
    double total = 0;
    for (int c = 0; c < kClassCount; ++c) {
      total += sums[g][c];
      if (!isLineClass(c) && (best < 0 || sums[g][c] > sums[g][best])) best = c;
    }
    // A region its class's own points anchor: votes that no class wins anywhere in it are the detector's
    // scattered false positives, not a defect.
    if (best >= 0 && total > 0 && sums[g][best] >= tau2 * total && decided[g][best] >= kAnchorPoints) regionClass[g] = best;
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
