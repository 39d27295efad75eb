#include "few_views.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>

#include "core/classes.h"

namespace dm::vote {

namespace {

// The vote's defect points on a grid of `eps` cells, for "is one within eps of this point".
class Near {
 public:
  explicit Near(double eps) : eps_(eps) {}
  void add(const Eigen::Vector3f& p) { cells_[key(cell(p))].push_back(p); }
  // Whether a point within eps of p was added.
  bool any(const Eigen::Vector3f& p) const {
    const Eigen::Vector3i c = cell(p);
    const float e2 = static_cast<float>(eps_ * eps_);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(c + Eigen::Vector3i(dx, dy, dz)));
          if (it == cells_.end()) continue;
          for (const auto& q : it->second)
            if ((q - p).squaredNorm() <= e2) return true;
        }
    return false;
  }

 private:
  Eigen::Vector3i cell(const Eigen::Vector3f& p) const {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / eps_)), static_cast<int>(std::floor(p.y() / eps_)),
                           static_cast<int>(std::floor(p.z() / eps_)));
  }
  static std::uint64_t key(const Eigen::Vector3i& c) {
    return (static_cast<std::uint64_t>(c.x() + (1 << 20)) << 42) | (static_cast<std::uint64_t>(c.y() + (1 << 20)) << 21) |
           static_cast<std::uint64_t>(c.z() + (1 << 20));
  }
  double eps_;
  std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3f>> cells_;
};

}  // namespace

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
  Near voted(eps);
  for (std::size_t i = 0; i < labels.cls.size(); ++i)
    if (labels.cls[i] >= 0) voted.add(points[i]);
  for (const auto& [i, c] : candidates) {
    if (voted.any(points[i])) continue;
    labels.cls[i] = c;
    labels.vd[i] = labels.vc[i] = 1.0f;
    ++st.kept;
  }
  return st;
}

}  // namespace dm::vote
