#include "few_views.h"

#include <cstdint>
#include <stdexcept>

#include "cluster/dbscan.h"
#include "core/classes.h"

namespace dm::vote {

FewViewStats fewViewDefects(const std::vector<Eigen::Vector3f>& points, std::span<const PointVotes> votes, Labels& labels,
                            std::uint32_t minViews, std::uint32_t floor, double eps) {
  if (points.size() != votes.size() || labels.cls.size() != votes.size())
    throw std::invalid_argument("fewViewDefects: points, votes and labels differ in size");
  if (minViews < 2) throw std::invalid_argument("fewViewDefects: two views at least must agree");
  if (!(eps > 0)) throw std::invalid_argument("fewViewDefects: eps must be > 0");
  FewViewStats st;
  if (minViews >= floor) return st;
  std::vector<std::pair<std::size_t, int>> candidates;
  for (std::size_t i = 0; i < votes.size(); ++i) {
    const PointVotes& v = votes[i];
    if (v.observations < minViews || v.observations >= floor || v.anyDefect != v.observations) continue;
    int cls = -1, classes = 0;
    for (int c = 0; c < kClassCount; ++c)
      if (v.perClass[c] > 0) ++classes, cls = v.perClass[c] == v.observations ? c : cls;
    if (classes == 1 && cls >= 0) candidates.push_back({i, cls});
  }
  st.unanimous = candidates.size();
  if (candidates.empty()) return st;
  std::vector<Eigen::Vector3f> voted, asked;
  for (std::size_t i = 0; i < labels.cls.size(); ++i)
    if (labels.cls[i] >= 0) voted.push_back(points[i]);
  for (const auto& [i, c] : candidates) asked.push_back(points[i]);
  const std::vector<bool> nearVoted = cluster::anyWithin(voted, asked, eps);
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (nearVoted[k]) continue;
    const auto [i, c] = candidates[k];
    labels.cls[i] = c;
    labels.vd[i] = labels.vc[i] = 1.0f;
    ++st.kept;
  }
  return st;
}

}  // namespace dm::vote
