#include "crack_strokes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "cluster/union_find.h"

namespace dm::quantify {

cv::Point2d directionInto(const std::vector<cv::Point>& px, bool atStart, int span, int skip) {
  const int n = static_cast<int>(px.size());
  if (n < 2) return {0, 0};
  const int m = std::min(n - 1, skip + span), s = std::min(skip, m / 2);
  const cv::Point2d d = atStart ? cv::Point2d(px[m] - px[s]) : cv::Point2d(px[n - 1 - m] - px[n - 1 - s]);
  const double l = cv::norm(d);
  return l > 0 ? d / l : cv::Point2d(0, 0);
}

namespace {

// The cells from a branch's fork to the junction it leaves its crack at, along the crack's arm that runs on through
// the fork (`partner`, from the junction), or 0. Where the branch's band and the crack's run as one, the band is wider
// than the crack's, the excess falling from the fork toward the junction; the junction lies about where it has fallen
// to half its value at the fork. On crack_trace_test's drawn branches (20-30 degrees off a meandering crack, masks
// 7.5 mm) the branch so measured came within 0.5 % of its length; with twice that stretch (where a linear fall would
// end) 5-6 % long, with none 3.5-6.5 % short. No excess at the fork (under a fifth of the crack's width): the
// branch leaves at an angle wide enough to fork where it leaves.
double branchStep(const std::vector<cv::Point>& partner, bool partnerFromStart, const cv::Mat& dist, int span, int reach) {
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  const int n = static_cast<int>(partner.size());
  if (n < reach + span) return 0;
  auto widthAt = [&](int i) { return 2.0 * dist.at<float>(partner[partnerFromStart ? i : n - 1 - i]); };
  std::vector<double> crack, excess;
  for (int i = reach; i < std::min(n, 2 * reach); ++i) crack.push_back(widthAt(i));
  const double wCrack = median(crack);
  for (int i = 0; i < reach; ++i) excess.push_back(widthAt(i) - wCrack);
  // Smoothed over a third of the junction's reach, so a ragged edge neither ends the stretch nor makes one.
  const int half = std::max(1, span / 3);
  auto smoothed = [&](int i) {
    std::vector<double> w;
    for (int k = std::max(0, i - half); k <= std::min(reach - 1, i + half); ++k) w.push_back(excess[k]);
    return median(w);
  };
  const double atFork = smoothed(0);
  if (atFork < 0.2 * wCrack) return 0;
  int last = 0;
  while (last + 1 < reach && smoothed(last + 1) > 0.5 * atFork) ++last;
  return std::min(last + 1, reach);
}

// A chain's end at a junction: `at` its pixel there, `into` its direction beyond the junction's reach.
struct Arm {
  int chain = -1, end = 0;
  cv::Point at;
  cv::Point2d into;
};

// branchStep for the arm `x` left unpaired at a junction (`arms`, `partnerOf` each paired arm's partner, -1 for
// none): the paired arm nearest its direction is the side of the crack it leaves from, and the one paired with that
// runs on through the fork, the two bands one along its first stretch. 0 where no arm pairs, or the nearest leaves
// at a right angle or wider (a T's bar).
double branchStepAt(const Skeleton& sk, const std::vector<Arm>& arms, const std::vector<int>& partnerOf, std::size_t x,
                    const cv::Mat& dist, int span, int reach) {
  int side = -1;
  for (std::size_t y = 0; y < arms.size(); ++y)
    if (partnerOf[y] >= 0 && (side < 0 || arms[y].into.dot(arms[x].into) > arms[side].into.dot(arms[x].into))) side = static_cast<int>(y);
  if (side < 0 || arms[side].into.dot(arms[x].into) <= 0) return 0;
  const Arm& partner = arms[partnerOf[side]];
  return branchStep(sk.chains[partner.chain].pixels, partner.end == 0, dist, span, reach);
}

}  // namespace

Strokes strokesOf(const Skeleton& sk, int span, int reach, double maxTurnDeg, const cv::Mat* dist) {
  const std::size_t nc = sk.chains.size(), nn = sk.nodes.size();
  Strokes out;
  auto isJunction = [&](int n) { return n >= 0 && sk.nodeDegree[n] >= 3; };
  // Junction nodes closer than `span` are one junction: thinning leaves a crossing as two nodes round a pinhole.
  cluster::UnionFind junction(nn);
  for (std::size_t a = 0; a < nn; ++a)
    for (std::size_t b = a + 1; b < nn; ++b)
      if (isJunction(static_cast<int>(a)) && isJunction(static_cast<int>(b)) && cv::norm(sk.nodes[a] - sk.nodes[b]) <= span)
        junction.unite(static_cast<int>(a), static_cast<int>(b));
  // A chain's node at one end; a chain the thinning left ending short of a junction (it ran into the pixels of a
  // pinhole's loop) ends at the junction within `span`. A closed loop has no ends.
  auto endNode = [&](std::size_t k, int end) {
    const auto& c = sk.chains[k];
    const int n = end == 0 ? c.nodeA : c.nodeB;
    if (n >= 0 || (c.nodeA < 0 && c.nodeB < 0)) return n;
    const cv::Point p = end == 0 ? c.pixels.front() : c.pixels.back();
    int best = -1;
    double bestD = span;
    for (std::size_t m = 0; m < nn; ++m)
      if (const double d = cv::norm(sk.nodes[m] - p); isJunction(static_cast<int>(m)) && d <= bestD) bestD = d, best = static_cast<int>(m);
    return best;
  };
  // Chains inside a junction: those between two of its nodes shorter than 2 `span` (a crossing's core, a pinhole's
  // loop), and stubs from it to a free end shorter than `span`.
  std::vector<char> inner(nc, 0);
  for (std::size_t k = 0; k < nc; ++k) {
    const int a = endNode(k, 0), b = endNode(k, 1), len = static_cast<int>(sk.chains[k].pixels.size());
    if (a < 0 || b < 0) continue;
    if (isJunction(a) && isJunction(b)) {
      if (len < 2 * span && junction.find(a) == junction.find(b)) inner[k] = 1;
    } else if ((isJunction(a) || isJunction(b)) && len < span) {
      inner[k] = 1;
    }
  }
  out.junctionOf.resize(nn);
  for (std::size_t n = 0; n < nn; ++n) out.junctionOf[n] = junction.find(static_cast<int>(n));

  std::map<int, std::vector<Arm>> arms;  // junction -> the chain ends there
  for (std::size_t k = 0; k < nc; ++k) {
    if (inner[k]) continue;
    for (int end = 0; end < 2; ++end)
      if (const int node = endNode(k, end); node >= 0) {
        const auto& px = sk.chains[k].pixels;
        arms[out.junctionOf[node]].push_back({static_cast<int>(k), end, end == 0 ? px.front() : px.back(), directionInto(px, end == 0, std::max(reach, 2 * span), span)});
      }
  }
  cluster::UnionFind stroke(nc);
  std::vector<std::tuple<int, double, int>> steps;          // (chain, cells crossed to its paired arm, junction)
  std::vector<std::pair<int, int>> unpaired;               // (chain, junction)
  std::vector<std::pair<int, double>> branchSteps;         // (chain, cells from its fork on to the junction)
  const double straight = -std::cos(maxTurnDeg * M_PI / 180);
  out.endAtJunction.assign(nc, {false, false});
  for (const auto& [j, a] : arms) {
    if (a.size() < 2) continue;  // a free end
    if (a.size() >= 3)
      for (const auto& arm : a) out.endAtJunction[arm.chain][arm.end] = true;
    std::vector<int> partnerOf(a.size(), -1);  // each arm's paired arm, -1 for none yet
    auto pair = [&](std::size_t x, std::size_t y) {
      partnerOf[x] = static_cast<int>(y), partnerOf[y] = static_cast<int>(x);
      stroke.unite(a[x].chain, a[y].chain);
      steps.emplace_back(a[x].chain, cv::norm(a[x].at - a[y].at), j);
    };
    if (a.size() == 2) {
      pair(0, 1);
      continue;
    }
    std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // (cosine of the arms' into-directions, x, y)
    for (std::size_t x = 0; x < a.size(); ++x)
      for (std::size_t y = x + 1; y < a.size(); ++y) pairs.emplace_back(a[x].into.dot(a[y].into), x, y);
    std::sort(pairs.begin(), pairs.end());

    for (const auto& [c, x, y] : pairs) {
      if (c > straight) break;
      if (partnerOf[x] < 0 && partnerOf[y] < 0) pair(x, y);
    }
    for (std::size_t x = 0; x < a.size(); ++x) {
      if (partnerOf[x] >= 0) continue;
      unpaired.emplace_back(a[x].chain, j);
      if (dist) branchSteps.emplace_back(a[x].chain, branchStepAt(sk, a, partnerOf, x, *dist, span, std::max(reach, 2 * span)));
    }
  }
  out.strokeOf.assign(nc, -1);
  std::map<int, int> index;
  for (std::size_t k = 0; k < nc; ++k) {
    if (inner[k]) continue;
    const auto [it, fresh] = index.try_emplace(stroke.find(static_cast<int>(k)), out.count);
    if (fresh) ++out.count;
    out.strokeOf[k] = it->second;
  }
  out.throughCells.assign(out.count, 0);
  out.endJunctions.resize(out.count);
  out.throughJunctions.resize(out.count);
  for (const auto& [chain, cells, j] : steps) {
    out.throughCells[out.strokeOf[chain]] += cells;
    out.throughJunctions[out.strokeOf[chain]].push_back(j);
  }
  out.branchCells.assign(out.count, 0);
  for (const auto& [chain, cells] : branchSteps) out.branchCells[out.strokeOf[chain]] += cells;
  for (const auto& [chain, j] : unpaired) {
    auto& e = out.endJunctions[out.strokeOf[chain]];
    if (std::find(e.begin(), e.end(), j) == e.end()) e.push_back(j);
  }
  return out;
}

namespace {

// The rows' columns (-1 for none) of the assignment, one column per row and one row per column, of the largest total
// weight (the Hungarian method on the square matrix of negated weights, padded with zeros).
std::vector<int> maxWeightAssignment(const std::vector<std::vector<double>>& w, int cols) {
  const int rows = static_cast<int>(w.size()), n = std::max(rows, cols);
  auto cost = [&](int i, int j) { return i < rows && j < cols ? -w[i][j] : 0.0; };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);  // p[j]: the row (1-based) given column j
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, kInf);
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      int j1 = 0;
      double delta = kInf;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = cost(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      for (int j = 0; j <= n; ++j)
        if (used[j]) u[p[j]] += delta, v[j] -= delta;
        else minv[j] -= delta;
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> out(rows, -1);
  for (int j = 1; j <= n; ++j)
    if (p[j] >= 1 && p[j] <= rows && j <= cols && w[p[j] - 1][j - 1] > 0) out[p[j] - 1] = j - 1;
  return out;
}

}  // namespace

std::vector<int> assignStrokes(const Strokes& s, const std::vector<std::vector<int>>& covered, const std::vector<int>& bins,
                               double minShare) {
  const int cracks = static_cast<int>(covered.size());
  auto claims = [&](int i, int k) { return covered[i][k] > 0 && covered[i][k] >= minShare * bins[k]; };
  std::vector<std::vector<double>> w(cracks, std::vector<double>(s.count, 0));
  for (int i = 0; i < cracks; ++i)
    for (int k = 0; k < s.count; ++k)
      if (claims(i, k)) w[i][k] = covered[i][k];
  std::vector<int> owner(s.count, -1);
  const auto first = maxWeightAssignment(w, s.count);
  for (int i = 0; i < cracks; ++i)
    if (first[i] >= 0) owner[first[i]] = i;
  auto has = [](const std::vector<int>& v, int x) { return std::find(v.begin(), v.end(), x) != v.end(); };
  // Whether stroke k is another crack than crack i's strokes: it meets one of them at a junction that either
  // passes through (a branch leaving it, a crack crossing it, the bar of its T).
  auto another = [&](int i, int k) {
    for (int m = 0; m < s.count; ++m) {
      if (owner[m] != i) continue;
      for (int j : s.endJunctions[k])
        if (has(s.throughJunctions[m], j)) return true;
      for (int j : s.throughJunctions[k])
        if (has(s.throughJunctions[m], j) || has(s.endJunctions[m], j)) return true;
    }
    return false;
  };
  // More strokes a crack's points lie along (its pieces across a gap, the arms of a fork it ends in), most covered
  // first, to the crack that covers each most, unless it is another crack that meets that one's strokes.
  std::vector<std::pair<int, int>> more;  // (covered, stroke)
  for (int k = 0; k < s.count; ++k)
    if (owner[k] < 0)
      for (int i = 0; i < cracks; ++i)
        if (claims(i, k)) more.emplace_back(covered[i][k], k);
  std::sort(more.rbegin(), more.rend());
  for (const auto& [c, k] : more) {
    if (owner[k] >= 0) continue;
    int best = -1;
    for (int i = 0; i < cracks; ++i)
      if (claims(i, k) && (best < 0 || covered[i][k] > covered[best][k])) best = i;
    if (best >= 0 && !another(best, k)) owner[k] = best;
  }
  // A crack given none takes the free stroke it lies along most, whatever the share.
  for (int i = 0; i < cracks; ++i) {
    if (has(owner, i)) continue;
    int best = -1;
    for (int k = 0; k < s.count; ++k)
      if (owner[k] < 0 && covered[i][k] > 0 && (best < 0 || covered[i][k] > covered[i][best])) best = k;
    if (best >= 0) owner[best] = i;
  }
  return owner;
}

}  // namespace dm::quantify
