// Small helpers shared by the clustering code: a union-find whose roots are the smallest member index (so
// results do not depend on the order of unions), and the lexicographic point order used to make every
// choice independent of the input order.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <numeric>
#include <vector>

namespace dm::cluster {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  // Every element in its set: each set ascending, the sets in the order of their smallest member.
  std::vector<std::vector<int>> groups() {
    std::vector<int> slot(parent.size(), -1);
    std::vector<std::vector<int>> out;
    for (int i = 0; i < static_cast<int>(parent.size()); ++i) {
      int& s = slot[find(i)];
      if (s < 0) {
        s = static_cast<int>(out.size());
        out.emplace_back();
      }
      out[s].push_back(i);
    }
    return out;
  }
};

inline bool lexLess(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  if (a.x() != b.x()) return a.x() < b.x();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.z() < b.z();
}

}  // namespace dm::cluster
