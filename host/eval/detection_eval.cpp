#include "detection_eval.h"

#include <algorithm>
#include <map>

namespace dm::eval {

DetectionScore scoreDetections(const std::vector<PredictedInstance>& predicted, const std::vector<int>& gtClass,
                               const std::function<std::vector<int>(std::uint32_t)>& gtNear, double minOverlap) {
  DetectionScore s;
  s.groundTruth = static_cast<int>(gtClass.size());
  s.predicted = static_cast<int>(predicted.size());
  s.matchOf.assign(predicted.size(), -1);
  struct Candidate {
    int onIt, instance, gt;
  };
  std::vector<Candidate> candidates;
  for (std::size_t k = 0; k < predicted.size(); ++k) {
    std::map<int, int> hits;
    for (std::uint32_t p : predicted[k].points)
      for (int g : gtNear(p))
        if (gtClass[g] == predicted[k].cls) ++hits[g];
    for (auto [g, n] : hits)
      if (n >= minOverlap * predicted[k].points.size()) candidates.push_back({n, static_cast<int>(k), g});
  }
  // Most points on a defect first; ties by instance then GT id (deterministic).
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.onIt != b.onIt) return a.onIt > b.onIt;
    return a.instance != b.instance ? a.instance < b.instance : a.gt < b.gt;
  });
  std::vector<char> gtUsed(gtClass.size(), 0);
  for (const Candidate& c : candidates) {
    if (gtUsed[c.gt] || s.matchOf[c.instance] >= 0) continue;
    gtUsed[c.gt] = 1;
    s.matchOf[c.instance] = c.gt;
    ++s.truePositives;
  }
  return s;
}

}  // namespace dm::eval
