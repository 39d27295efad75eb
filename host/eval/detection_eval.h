// Defect-level detection evaluation (paper 000 §3.3.1): predicted instances matched to ground-truth defects.
// An instance matches a GT defect of the same class when at least `minOverlap` of its points lie on that
// defect (within `toleranceMm` of its geometry); each GT defect is matched once (the instance with the most
// points on it wins), every other instance is a false positive (duplicates included).
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

namespace dm::eval {

struct DetectionScore {
  int groundTruth = 0, predicted = 0, truePositives = 0;
  double precision() const { return predicted ? double(truePositives) / predicted : 0; }
  double recall() const { return groundTruth ? double(truePositives) / groundTruth : 0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0;
  }
  std::vector<int> matchOf;  // per predicted instance: the GT defect id it matched, or -1
};

struct PredictedInstance {
  int cls = 0;
  std::vector<std::uint32_t> points;
};

// `onDefect(point, gtId)`: whether point lies on GT defect gtId; `gtOfPoint(point)`: candidate GT ids near it.
DetectionScore scoreDetections(const std::vector<PredictedInstance>& predicted, const std::vector<int>& gtClass,
                               const std::function<std::vector<int>(std::uint32_t)>& gtNear, double minOverlap = 0.3);

}  // namespace dm::eval
