// DBSCAN over FLANN radius search (exact k-d tree), in millimetres. The result does not depend on the
// order of the input points: core points form clusters by connectivity, a border point joins the cluster of
// its nearest core neighbour, and clusters are numbered by their lexicographically smallest point.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dm::cluster {

struct DbscanOptions {
  double eps = 0;  // neighbourhood radius (mm); > 0
  int minPts = 5;  // points within eps (the point itself included) that make a core point
};

struct DbscanResult {
  std::vector<int> label;  // per point: cluster index, or -1 for noise
  int clusters = 0;
};

DbscanResult dbscan(const std::vector<Eigen::Vector3f>& points, const DbscanOptions& options);

// Radius neighbours of every point (itself included), from FLANN in batches; sorted by index.
std::vector<std::vector<std::uint32_t>> radiusNeighbours(const std::vector<Eigen::Vector3f>& points, double radius);

// For each of `queries`, whether any of `points` lies within `radius` of it (the same FLANN radius search).
std::vector<bool> anyWithin(const std::vector<Eigen::Vector3f>& points, const std::vector<Eigen::Vector3f>& queries,
                            double radius);

// Median distance from a point to its k-th nearest other point (over a sample of up to 2000 points): the
// k-distance DBSCAN's radius is usually chosen from.
double medianKDistance(const std::vector<Eigen::Vector3f>& points, int k);

}  // namespace dm::cluster
