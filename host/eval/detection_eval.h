// Defect-level detection evaluation (paper 000 §3.3.1): predicted instances matched to ground-truth defects.
// An instance matches a GT defect of the same class when at least `minOverlap` of its points lie on that
// defect (within `toleranceMm` of its geometry); each GT defect is matched once (the instance with the most
// points on it wins), every other instance is a false positive (duplicates included).
#pragma once
#include <cstdint>
#include <functional>
#include <string>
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

// The GT defects an instance's points lie on, whatever their class: (GT id, points on it), most first.
struct Overlap {
  int gt = 0, points = 0;
};
std::vector<std::vector<Overlap>> overlaps(const std::vector<PredictedInstance>& predicted,
                                           const std::function<std::vector<int>(std::uint32_t)>& gtNear);

// What went wrong where the protocol did not match. A false positive is a "fragment" (at least `minOverlap` of
// its points on a defect of its class that another instance matched: a second piece or a duplicate), a "class
// swap" (that much on a defect of another class), "beside" (some points on a defect of its class, too few), or,
// on no defect at all, a "speck" (under `speckPoints` points) or a "false detection" (a stain, a joint, a tie
// hole the detector took for a defect; nameDistractors names those the ground truth lists, leaving the detections
// on bare concrete). A miss is "detected as another class" (an instance of another class has
// at least `minOverlap` of its points on it), "in pieces or beside" (instances of its class touch it, none
// enough) or "not detected".
struct FalsePositive {
  int instance = 0;
  std::string kind;
  int gt = -1;          // the defect it lies on, if any
  int distractor = -1;  // the distractor it lies on (nameDistractors), if any
};
struct Miss {
  int gt = 0;
  std::string kind;
  int instance = -1;  // the instance that lies on it, if any
};
struct Mistakes {
  std::vector<FalsePositive> falsePositives;
  std::vector<Miss> misses;
};
Mistakes explainMistakes(const std::vector<PredictedInstance>& predicted, const std::vector<int>& gtClass,
                         const DetectionScore& score, const std::vector<std::vector<Overlap>>& overlaps,
                         double minOverlap = 0.3, int speckPoints = 30);

// Where the scene's ground truth lists its distractors (synthetic scenes: stains, formwork joints, tie holes): a
// false positive on no defect of its class ("false detection", "speck", "beside") with at least `minOverlap` of its
// points on one distractor is a "distractor", the detector's consistent mistake on something that is there, told
// apart from a "false detection" on bare concrete. `distractorOf(point)`: the distractor it lies on, -1 none.
void nameDistractors(Mistakes& mistakes, const std::vector<PredictedInstance>& predicted,
                     const std::function<int(std::uint32_t)>& distractorOf, double minOverlap = 0.3);

}  // namespace dm::eval
