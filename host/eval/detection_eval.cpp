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

std::vector<std::vector<Overlap>> overlaps(const std::vector<PredictedInstance>& predicted,
                                           const std::function<std::vector<int>(std::uint32_t)>& gtNear) {
  std::vector<std::vector<Overlap>> out(predicted.size());
  for (std::size_t k = 0; k < predicted.size(); ++k) {
    std::map<int, int> hits;
    for (std::uint32_t p : predicted[k].points)
      for (int g : gtNear(p)) ++hits[g];
    for (auto [g, n] : hits) out[k].push_back({g, n});
    std::sort(out[k].begin(), out[k].end(), [](const Overlap& a, const Overlap& b) {
      return a.points != b.points ? a.points > b.points : a.gt < b.gt;
    });
  }
  return out;
}

Mistakes explainMistakes(const std::vector<PredictedInstance>& predicted, const std::vector<int>& gtClass,
                         const DetectionScore& score, const std::vector<std::vector<Overlap>>& ov, double minOverlap,
                         int speckPoints) {
  Mistakes m;
  std::vector<char> matched(gtClass.size(), 0);
  for (int g : score.matchOf)
    if (g >= 0) matched[g] = 1;
  for (std::size_t k = 0; k < predicted.size(); ++k) {
    if (score.matchOf[k] >= 0) continue;
    const auto n = static_cast<double>(predicted[k].points.size());
    FalsePositive fp{static_cast<int>(k), "", -1};
    for (const Overlap& o : ov[k]) {  // most points first
      const bool same = gtClass[o.gt] == predicted[k].cls, enough = o.points >= minOverlap * n;
      if (enough) {
        fp.kind = same ? "fragment" : "class swap", fp.gt = o.gt;
        break;
      }
      if (same && fp.kind.empty()) fp.kind = "beside", fp.gt = o.gt;
    }
    if (fp.kind.empty()) fp.kind = n < speckPoints ? "speck" : "false detection";
    m.falsePositives.push_back(fp);
  }
  for (std::size_t g = 0; g < gtClass.size(); ++g) {
    if (matched[g]) continue;
    Miss miss{static_cast<int>(g), "not detected", -1};
    int bestOther = 0, bestSame = 0;
    for (std::size_t k = 0; k < predicted.size(); ++k)
      for (const Overlap& o : ov[k]) {
        if (o.gt != static_cast<int>(g)) continue;
        const bool same = gtClass[g] == predicted[k].cls;
        if (!same && o.points >= minOverlap * predicted[k].points.size() && o.points > bestOther)
          bestOther = o.points, miss.kind = "detected as another class", miss.instance = static_cast<int>(k);
        if (same && bestOther == 0 && o.points > bestSame) bestSame = o.points, miss.kind = "in pieces or beside", miss.instance = static_cast<int>(k);
      }
    m.misses.push_back(miss);
  }
  return m;
}

void nameDistractors(Mistakes& m, const std::vector<PredictedInstance>& predicted,
                     const std::function<int(std::uint32_t)>& distractorOf, double minOverlap) {
  for (auto& fp : m.falsePositives) {
    if (fp.kind != "false detection" && fp.kind != "speck" && fp.kind != "beside") continue;
    const auto& pts = predicted[fp.instance].points;
    std::map<int, int> on;
    for (std::uint32_t p : pts)
      if (const int d = distractorOf(p); d >= 0) ++on[d];
    int best = -1, most = 0;
    for (const auto& [d, n] : on)
      if (n > most) best = d, most = n;
    if (best >= 0 && most >= minOverlap * static_cast<double>(pts.size())) {
      fp.kind = "distractor";
      fp.distractor = best;
      fp.gt = -1;
    }
  }
}

}  // namespace dm::eval
