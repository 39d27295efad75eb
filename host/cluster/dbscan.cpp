#include "dbscan.h"

#include <algorithm>
#include <flann/flann.hpp>
#include <numeric>
#include <stdexcept>

#include "union_find.h"

namespace dm::cluster {

namespace {

using FlannIndex = flann::Index<flann::L2_Simple<float>>;

// For each of `queries`, the indices of `points` within `radius` (at most `maxNeighbours`; -1 all).
template <class Visit>
void forEachNeighbourhood(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& queries,
                          double radius, Visit visit, int maxNeighbours = -1) {
  if (points.empty() || queries.empty()) return;
  flann::Matrix<float> data(const_cast<float*>(points[0].data()), points.size(), 3);
  FlannIndex index(data, flann::KDTreeSingleIndexParams(12));
  index.buildIndex();
  flann::SearchParams sp;
  sp.cores = 0;  // all cores
  sp.sorted = false;
  sp.max_neighbors = maxNeighbours;
  const std::size_t batch = 1 << 16;
  std::vector<std::vector<std::size_t>> ind;
  std::vector<std::vector<float>> dist;
  for (std::size_t first = 0; first < queries.size(); first += batch) {
    const std::size_t n = std::min(batch, queries.size() - first);
    flann::Matrix<float> q(const_cast<float*>(queries[first].data()), n, 3);
    // FLANN's L2 works on squared distances; a tiny slack keeps points exactly at eps inside.
    index.radiusSearch(q, ind, dist, static_cast<float>(radius * radius * (1 + 1e-6)), sp);
    for (std::size_t i = 0; i < n; ++i) visit(first + i, ind[i]);
  }
}

}  // namespace

std::vector<std::vector<std::uint32_t>> radiusNeighbours(const std::vector<Eigen::Vector3f>& points, double radius) {
  std::vector<std::vector<std::uint32_t>> out(points.size());
  forEachNeighbourhood(points, points, radius, [&](std::size_t i, const std::vector<std::size_t>& nb) {
    out[i].assign(nb.begin(), nb.end());
    std::sort(out[i].begin(), out[i].end());
  });
  return out;
}

std::vector<bool> anyWithin(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& queries,
                            double radius) {
  std::vector<bool> out(queries.size(), false);
  forEachNeighbourhood(points, queries, radius, [&](std::size_t i, const std::vector<std::size_t>& nb) { out[i] = !nb.empty(); }, 1);
  return out;
}

DbscanResult dbscan(const std::vector<Eigen::Vector3f>& points, const DbscanOptions& o) {
  if (!(o.eps > 0)) throw std::invalid_argument("dbscan: eps must be > 0 mm");
  if (o.minPts < 1) throw std::invalid_argument("dbscan: minPts must be >= 1");
  const std::size_t n = points.size();
  DbscanResult r;
  r.label.assign(n, -1);
  if (n == 0) return r;
  // Pass 1: core points.
  std::vector<char> core(n, 0);
  forEachNeighbourhood(points, points, o.eps, [&](std::size_t i, const std::vector<std::size_t>& nb) {
    core[i] = static_cast<int>(nb.size()) >= o.minPts;
  });
  // Pass 2: connect core points; remember each border point's nearest core neighbour.
  UnionFind uf(n);
  std::vector<int> nearestCore(n, -1);
  std::vector<float> nearestDist(n, 0);
  forEachNeighbourhood(points, points, o.eps, [&](std::size_t i, const std::vector<std::size_t>& nb) {
    for (std::size_t j : nb) {
      if (!core[j] || j == i) continue;
      if (core[i]) {
        uf.unite(static_cast<int>(i), static_cast<int>(j));
      } else {
        const float d = (points[i] - points[j]).squaredNorm();
        // Nearest core neighbour; ties go to the lexicographically smaller point (order independent).
        if (nearestCore[i] < 0 || d < nearestDist[i] ||
            (d == nearestDist[i] && lexLess(points[j], points[nearestCore[i]]))) {
          nearestCore[i] = static_cast<int>(j);
          nearestDist[i] = d;
        }
      }
    }
  });
  // Number clusters by their lexicographically smallest member.
  std::vector<int> rootOf(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    if (core[i])
      rootOf[i] = uf.find(static_cast<int>(i));
    else if (nearestCore[i] >= 0)
      rootOf[i] = uf.find(nearestCore[i]);
  }
  std::vector<int> smallest(n, -1);  // per root: index of its smallest member
  for (std::size_t i = 0; i < n; ++i) {
    const int root = rootOf[i];
    if (root < 0) continue;
    if (smallest[root] < 0 || lexLess(points[i], points[smallest[root]])) smallest[root] = static_cast<int>(i);
  }
  std::vector<int> roots;
  for (std::size_t i = 0; i < n; ++i)
    if (smallest[i] >= 0) roots.push_back(static_cast<int>(i));
  std::sort(roots.begin(), roots.end(),
            [&](int a, int b) { return lexLess(points[smallest[a]], points[smallest[b]]); });
  std::vector<int> number(n, -1);
  for (std::size_t k = 0; k < roots.size(); ++k) number[roots[k]] = static_cast<int>(k);
  for (std::size_t i = 0; i < n; ++i)
    if (rootOf[i] >= 0) r.label[i] = number[rootOf[i]];
  r.clusters = static_cast<int>(roots.size());
  return r;
}

double medianKDistance(const std::vector<Eigen::Vector3f>& points, int k) {
  if (points.size() < 2 || k < 1) return 0;
  const int kk = std::min<int>(k, static_cast<int>(points.size()) - 1);
  flann::Matrix<float> data(const_cast<float*>(points[0].data()), points.size(), 3);
  FlannIndex index(data, flann::KDTreeSingleIndexParams(12));
  index.buildIndex();
  const std::size_t step = std::max<std::size_t>(1, points.size() / 2000);
  std::vector<float> d;
  std::vector<std::vector<std::size_t>> ind;
  std::vector<std::vector<float>> dist;
  for (std::size_t i = 0; i < points.size(); i += step) {
    flann::Matrix<float> q(const_cast<float*>(points[i].data()), 1, 3);
    index.knnSearch(q, ind, dist, kk + 1, flann::SearchParams(-1));
    if (static_cast<int>(dist[0].size()) == kk + 1) d.push_back(std::sqrt(dist[0][kk]));
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace dm::cluster
