// The clustering benchmark: no GPU path, so its own table (ours vs the peer library).
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace dm::bench {

struct ClusterRow {
  std::size_t points = 0;
  double eps = 0;
  double dbscanMs = 0, dbscanPeakMb = 0;  // our DBSCAN stage alone
  double fullMs = 0, fullPeakMb = 0;      // DBSCAN + direction split + remerge (all points as cracks)
  int clusters = 0, instances = 0;
  std::string peer;  // "open3d" when built with it
  double peerMs = 0, peerPeakMb = 0;
  int peerClusters = 0;
  double agreement = 0;  // fraction of points labelled alike, cluster for cluster
};

std::vector<ClusterRow> runClusterBench(const std::vector<std::size_t>& sizes);

}  // namespace dm::bench
