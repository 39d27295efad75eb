// Clustering labelled defect points into defect instances (paper 000 §2.5): per class, DBSCAN; then for
// cracks a direction-aware split (local PCA orientation; neighbouring groups whose principal directions
// differ by more than an angle are cut apart, so crossing cracks separate) and a remerge (pieces, across
// DBSCAN clusters too, whose directions agree and whose ends face each other across a short gap are joined,
// restoring a crack that a gap or the split cut in two). Area classes are not direction-split.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace dm::cluster {

struct ClusterOptions {
  double eps = 0;                  // DBSCAN radius (mm); 0: 1.5 x the median distance to the minPts-th neighbour
  int minPts = 5;                  // DBSCAN core threshold (points within eps, itself included)
  double pcaRadius = 0;            // neighbourhood for local orientation (mm); 0: 4 x eps
  double junctionLinearity = 0.6;  // (l1 - l2) / l1 below this: a junction point, not direction-split
  double splitAngleDeg = 30;       // neighbouring points whose directions differ by more are cut apart
  double mergeAngleDeg = 20;       // pieces across a gap whose end directions (and the gap) agree within this rejoin;
                                   // touching pieces rejoin within splitAngleDeg
  double remergeGap = 0;           // largest end-to-end gap bridged (mm); 0: 3 x pcaRadius (spans a junction)
  int minPiece = 0;                // pieces smaller than this join their nearest neighbour; 0: minPts
  // Throws std::invalid_argument naming the option (config names) when a value is out of range.
  void check() const;
};

struct Instance {
  int id = 0;
  int cls = 0;
  std::vector<std::uint32_t> points;  // indices into the input, ascending
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: principal directions, largest variance first
  Eigen::Vector3d extent = Eigen::Vector3d::Zero();    // size along each axis (mm)
};

struct ClusterResult {
  std::vector<Instance> instances;  // ordered by class, then by lexicographically smallest point; id = index
  std::vector<int> instanceOf;      // per input point: instance id or -1 (noise, or unlabelled)
  double eps = 0;                   // the DBSCAN radius used
};

// `cls[i]` is point i's class (0..8), or -1 for points that are not defect points (ignored).
ClusterResult clusterDefects(const std::vector<Eigen::Vector3f>& points, const std::vector<int>& cls,
                             const ClusterOptions& options);

// Principal axes of a point set: centroid, axes (columns, largest first), eigenvalues (descending).
void principalAxes(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>& members,
                   Eigen::Vector3d& centroid, Eigen::Matrix3d& axes, Eigen::Vector3d& eigenvalues);

// An instance's centroid, axes and extent from its points.
void describe(Instance& instance, const std::vector<Eigen::Vector3f>& points);

// Points moved out of their instances into new ones, appended in the order given (another crack the clustering gave
// an instance, split off): `parts[k]` is (instance, indices into its `points`); an instance keeps what no part takes.
ClusterResult splitInstances(const ClusterResult& clusters, const std::vector<Eigen::Vector3f>& points,
                             const std::vector<std::pair<int, std::vector<std::size_t>>>& parts);

// The instances regrouped: each group of instance indices (in the order given) becomes one instance, its points
// the members' (a crack measured in pieces joined); ids are the new order.
ClusterResult joinInstances(const ClusterResult& clusters, const std::vector<Eigen::Vector3f>& points,
                            const std::vector<std::vector<int>>& groups);

}  // namespace dm::cluster
