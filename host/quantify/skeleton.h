// The skeleton of a crack region as a graph of pixel chains: Zhang-Suen thinning, then chains traced between
// nodes (end points and junctions, told apart by the crossing number so a staircase corner is not a
// junction), then spurs pruned: a chain from a junction to a free end shorter than `spurFactor` x the
// region's local width at the junction is a thinning artefact, not a branch of the crack.
#pragma once
#include <opencv2/core.hpp>
#include <vector>

namespace dm::quantify {

struct SkeletonChain {
  std::vector<cv::Point> pixels;  // ordered, end node to end node (a closed loop repeats no pixel)
  int nodeA = -1, nodeB = -1;     // indices into Skeleton::nodes; -1 for a closed loop
};

struct Skeleton {
  std::vector<cv::Point> nodes;
  std::vector<int> nodeDegree;  // crossing number: 1 an end, >= 3 a junction
  std::vector<SkeletonChain> chains;
  int prunedSpurs = 0;
};

// `region`: CV_8U, non-zero inside.
Skeleton skeletonize(const cv::Mat& region, double spurFactor = 1.5);

// A skeleton laid on a raster of `cellMm` cells, measured: each chain Gaussian-smoothed (sigma 1.5 cells, as the
// image skeletons are, so the staircase of a diagonal does not count) and its steps summed; the end-to-end length
// between the farthest free ends (nodes of degree 1).
struct SkeletonLength {
  double length = 0, endToEnd = 0;  // mm
};
SkeletonLength skeletonLength(const Skeleton& s, double cellMm);
// Each chain's smoothed length (mm), and its smoothed pixels (cells).
std::vector<double> chainLengths(const Skeleton& s, double cellMm, std::vector<std::vector<cv::Point2d>>* smoothed = nullptr);

}  // namespace dm::quantify
