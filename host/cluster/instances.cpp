#include "instances.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "dbscan.h"
#include "union_find.h"

namespace dm::cluster {

using Eigen::Vector3d;
using Eigen::Vector3f;
using Index = std::uint32_t;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// A piece of a split cluster: all its members, and its core (members that are not junction points), from
// which its ends and directions are measured.
struct Split {
  std::vector<Index> members, core;
};

// One piece of a crack cluster, summarised for remerging.
struct Piece {
  std::vector<Index> members;  // indices into the class's point list
  Vector3d centroid, dir;
  Vector3d endA, endB;  // extreme members along dir
  Vector3d dirA, dirB;  // direction of the piece near each end
};

Piece summarise(const std::vector<Vector3f>& pts, Split split, double endLength) {
  Piece p;
  p.members = std::move(split.members);
  const std::vector<Index>& core = split.core.empty() ? p.members : split.core;
  Eigen::Matrix3d axes;
  Vector3d ev;
  principalAxes(pts, core, p.centroid, axes, ev);
  p.dir = axes.col(0);
  double lo = 1e300, hi = -1e300;
  for (Index m : core) {
    const double s = (pts[m].cast<double>() - p.centroid).dot(p.dir);
    if (s < lo) lo = s, p.endA = pts[m].cast<double>();
    if (s > hi) hi = s, p.endB = pts[m].cast<double>();
  }
  for (int e = 0; e < 2; ++e) {
    const Vector3d end = e == 0 ? p.endA : p.endB;
    std::vector<Index> near;
    for (Index m : core)
      if ((pts[m].cast<double>() - end).norm() <= endLength) near.push_back(m);
    Vector3d c, ev;
    Eigen::Matrix3d axes;
    principalAxes(pts, near, c, axes, ev);
    (e == 0 ? p.dirA : p.dirB) = near.size() >= 3 ? Vector3d(axes.col(0)) : p.dir;
  }
  return p;
}

double lineAngle(const Vector3d& a, const Vector3d& b) { return std::acos(std::min(1.0, std::abs(a.dot(b)))); }

// Splits one crack cluster (indices into pts) by local direction; returns the pieces.
std::vector<Split> directionSplit(const std::vector<Vector3f>& pts, const std::vector<Index>& cluster,
                                  const std::vector<std::vector<Index>>& pcaNb,
                                  const std::vector<std::vector<Index>>& epsNb, const ClusterOptions& o, int minPiece) {
  const std::size_t n = cluster.size();
  std::vector<int> local(pts.size(), -1);
  for (std::size_t k = 0; k < n; ++k) local[cluster[k]] = static_cast<int>(k);
  std::vector<Vector3d> dir(n);
  std::vector<char> junction(n, 0);
  std::vector<double> linearityOf(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    std::vector<Index> nb;
    for (Index j : pcaNb[cluster[k]])
      if (local[j] >= 0) nb.push_back(j);
    Vector3d c, ev;
    Eigen::Matrix3d axes;
    principalAxes(pts, nb, c, axes, ev);
    dir[k] = axes.col(0);
    linearityOf[k] = ev[0] > 0 ? (ev[0] - ev[1]) / ev[0] : 0;
    junction[k] = nb.size() < 3 || linearityOf[k] < o.junctionLinearity;
  }
  // Grow pieces from the most linear points: a point joins a piece when its direction is within the split
  // angle of the piece's seed direction (not merely of its neighbour's, so a chain of slowly turning
  // directions through a junction cannot bridge two crossing cracks).
  const double cosSplit = std::cos(o.splitAngleDeg * kDeg);
  std::vector<Index> seeds;
  for (std::size_t k = 0; k < n; ++k)
    if (!junction[k]) seeds.push_back(static_cast<Index>(k));
  std::vector<int> pieceId(n, -1);
  {
    std::vector<double> lin(n, 0);
    for (std::size_t k = 0; k < n; ++k) lin[k] = linearityOf[k];
    std::sort(seeds.begin(), seeds.end(), [&](Index a, Index b) {
      if (lin[a] != lin[b]) return lin[a] > lin[b];
      return lexLess(pts[cluster[a]], pts[cluster[b]]);
    });
  }
  std::vector<int> size;
  for (Index seed : seeds) {
    if (pieceId[seed] >= 0) continue;
    const int id = static_cast<int>(size.size());
    size.push_back(0);
    const Vector3d ref = dir[seed];
    std::vector<Index> stack{seed};
    pieceId[seed] = id;
    while (!stack.empty()) {
      const Index k = stack.back();
      stack.pop_back();
      ++size[id];
      for (Index j : epsNb[cluster[k]]) {
        const int l = local[j];
        if (l < 0 || junction[l] || pieceId[l] >= 0 || std::abs(ref.dot(dir[l])) < cosSplit) continue;
        pieceId[l] = id;
        stack.push_back(static_cast<Index>(l));
      }
    }
  }
  std::vector<int> owner(n, -1);
  std::vector<Index> anchors;
  for (std::size_t k = 0; k < n; ++k)
    if (pieceId[k] >= 0 && size[pieceId[k]] >= minPiece) {
      owner[k] = pieceId[k];
      anchors.push_back(static_cast<Index>(k));
    }
  if (anchors.empty()) return {Split{cluster, cluster}};  // all junction or tiny: keep the cluster whole
  // Junction points and small pieces join outwards, round by round: an unassigned point takes the owner of
  // its nearest eps-neighbour assigned in an earlier round (ties: the lexicographically smaller neighbour).
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<std::pair<Index, int>> adopt;
    for (std::size_t k = 0; k < n; ++k) {
      if (owner[k] >= 0) continue;
      int best = -1;
      double bestD = 1e300;
      Index bestJ = 0;
      for (Index j : epsNb[cluster[k]]) {
        const int l = local[j];
        if (l < 0 || owner[l] < 0) continue;
        const double d = (pts[cluster[k]] - pts[j]).squaredNorm();
        if (d < bestD || (d == bestD && lexLess(pts[j], pts[bestJ]))) best = owner[l], bestD = d, bestJ = j;
      }
      if (best >= 0) adopt.push_back({static_cast<Index>(k), best});
    }
    for (auto [k, who] : adopt) owner[k] = who;
    changed = !adopt.empty();
  }
  for (std::size_t k = 0; k < n; ++k)
    if (owner[k] < 0) owner[k] = owner[anchors.front()];  // not eps-connected to any piece (cannot happen in a cluster)
  std::vector<Split> pieces;
  std::vector<int> pieceOf(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    const int o2 = owner[k];
    if (pieceOf[o2] < 0) {
      pieceOf[o2] = static_cast<int>(pieces.size());
      pieces.emplace_back();
    }
    pieces[pieceOf[o2]].members.push_back(cluster[k]);
    if (!junction[k] && pieceId[k] == o2) pieces[pieceOf[o2]].core.push_back(cluster[k]);
  }
  return pieces;
}

}  // namespace

void principalAxes(const std::vector<Vector3f>& pts, const std::vector<Index>& members, Vector3d& centroid,
                   Eigen::Matrix3d& axes, Vector3d& ev) {
  centroid.setZero();
  for (Index m : members) centroid += pts[m].cast<double>();
  centroid /= std::max<std::size_t>(1, members.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (Index m : members) {
    const Vector3d d = pts[m].cast<double>() - centroid;
    cov += d * d.transpose();
  }
  cov /= std::max<std::size_t>(1, members.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  for (int i = 0; i < 3; ++i) {  // descending
    ev[i] = std::max(0.0, es.eigenvalues()[2 - i]);
    Vector3d a = es.eigenvectors().col(2 - i);
    // Sign convention: the largest component positive, so axes do not flip with the input order.
    Eigen::Index k;
    a.cwiseAbs().maxCoeff(&k);
    if (a[k] < 0) a = -a;
    axes.col(i) = a;
  }
}

void ClusterOptions::check() const {
  auto fail = [](const std::string& m) { throw std::invalid_argument("cluster." + m); };
  auto nonNegative = [&](double v, const char* name) {
    if (!(v >= 0) || !std::isfinite(v)) fail(std::string(name) + " must be >= 0 (0: automatic)");
  };
  nonNegative(eps, "eps_mm");
  nonNegative(pcaRadius, "pca_radius_mm");
  nonNegative(remergeGap, "remerge_gap_mm");
  if (minPts < 1) fail("min_pts must be >= 1");
  if (minPiece < 0) fail("min_piece must be >= 0 (0: min_pts)");
  if (!(splitAngleDeg > 0 && splitAngleDeg <= 90)) fail("split_angle_deg must be in (0, 90]");
  if (!(mergeAngleDeg > 0 && mergeAngleDeg <= 90)) fail("merge_angle_deg must be in (0, 90]");
  if (!(junctionLinearity >= 0 && junctionLinearity <= 1)) fail("junction linearity must be in [0, 1]");
}

ClusterResult clusterDefects(const std::vector<Vector3f>& points, const std::vector<int>& cls,
                             const ClusterOptions& o) {
  if (cls.size() != points.size())
    throw std::invalid_argument("cluster: " + std::to_string(cls.size()) + " labels for " +
                                std::to_string(points.size()) + " points");
  ClusterResult out;
  out.instanceOf.assign(points.size(), -1);
  std::vector<Vector3f> labelled;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (cls[i] >= 0) labelled.push_back(points[i]);
  out.eps = o.eps > 0 ? o.eps : 1.5 * medianKDistance(labelled, o.minPts);
  if (labelled.size() < 2 || !(out.eps > 0)) return out;
  const double pcaR = o.pcaRadius > 0 ? o.pcaRadius : 4.0 * out.eps;
  const double gapMax = o.remergeGap > 0 ? o.remergeGap : 3.0 * pcaR;
  const int minPiece = o.minPiece > 0 ? o.minPiece : o.minPts;

  struct Raw {
    int cls;
    std::vector<Index> members;  // global indices
  };
  std::vector<Raw> raw;
  for (int c = 0; c <= 8; ++c) {
    std::vector<Index> global;
    std::vector<Vector3f> pts;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (cls[i] == c) {
        global.push_back(static_cast<Index>(i));
        pts.push_back(points[i]);
      }
    if (pts.empty()) continue;
    const DbscanResult db = dbscan(pts, {out.eps, o.minPts});
    std::vector<std::vector<Index>> clusters(db.clusters);
    for (std::size_t k = 0; k < pts.size(); ++k)
      if (db.label[k] >= 0) clusters[db.label[k]].push_back(static_cast<Index>(k));
    std::vector<std::vector<Index>> pieces;
    if (c != 0) {
      pieces = std::move(clusters);
    } else {
      const auto epsNb = radiusNeighbours(pts, out.eps);
      const auto pcaNb = radiusNeighbours(pts, pcaR);
      // Remerge collinear pieces whose facing ends are within the gap.
      std::vector<Piece> sum;
      for (const auto& cl : clusters)
        for (auto& p : directionSplit(pts, cl, pcaNb, epsNb, o, minPiece))
          sum.push_back(summarise(pts, std::move(p), 2 * pcaR));
      struct Pair {
        double gap;
        int a, b;
      };
      std::vector<Pair> pairs;
      for (std::size_t a = 0; a < sum.size(); ++a)
        for (std::size_t b = a + 1; b < sum.size(); ++b) {
          // The facing ends: the closest pair of ends, with the pieces' directions there.
          double gap = 1e300;
          Vector3d link = Vector3d::Zero(), da = Vector3d::Zero(), db = Vector3d::Zero();
          for (int ea = 0; ea < 2; ++ea)
            for (int eb = 0; eb < 2; ++eb) {
              const Vector3d l = (eb ? sum[b].endB : sum[b].endA) - (ea ? sum[a].endB : sum[a].endA);
              if (l.norm() < gap)
                gap = l.norm(), link = l, da = ea ? sum[a].dirB : sum[a].dirA, db = eb ? sum[b].dirB : sum[b].dirA;
            }
          // Touching pieces (a cut made by the split, where the crack turned) rejoin when their directions at
          // the cut agree within the split angle; pieces across a gap need the merge angle, and their ends
          // must face each other.
          if (gap > gapMax) continue;
          const bool touching = gap <= out.eps;
          if (lineAngle(da, db) > (touching ? o.splitAngleDeg : o.mergeAngleDeg) * kDeg) continue;
          // Facing: the link's sideways offset from either end's line is at most eps plus the gap times
          // sin(merge angle) (a jagged crack's ends are offset by about its width; parallel cracks by more).
          const double side = out.eps + gap * std::sin(o.mergeAngleDeg * kDeg);
          if (!touching && ((link - link.dot(da) * da).norm() > side || (link - link.dot(db) * db).norm() > side))
            continue;
          pairs.push_back({gap, static_cast<int>(a), static_cast<int>(b)});
        }
      std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
        return x.gap != y.gap ? x.gap < y.gap : (x.a != y.a ? x.a < y.a : x.b < y.b);
      });
      UnionFind uf(sum.size());
      for (const Pair& p : pairs) uf.unite(p.a, p.b);
      std::vector<std::vector<Index>> merged(sum.size());
      for (std::size_t a = 0; a < sum.size(); ++a)
        merged[uf.find(static_cast<int>(a))].insert(merged[uf.find(static_cast<int>(a))].end(), sum[a].members.begin(),
                                                    sum[a].members.end());
      pieces.clear();
      for (auto& m : merged)
        if (!m.empty()) pieces.push_back(std::move(m));
    }
    for (auto& p : pieces) {
      Raw r{c, {}};
      for (Index k : p) r.members.push_back(global[k]);
      std::sort(r.members.begin(), r.members.end());
      raw.push_back(std::move(r));
    }
  }
  // Deterministic order: class, then the lexicographically smallest point.
  auto smallest = [&](const Raw& r) {
    Index best = r.members.front();
    for (Index m : r.members)
      if (lexLess(points[m], points[best])) best = m;
    return points[best];
  };
  std::vector<std::pair<Vector3f, int>> keys;
  for (std::size_t i = 0; i < raw.size(); ++i) keys.push_back({smallest(raw[i]), static_cast<int>(i)});
  std::vector<int> order(raw.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (raw[a].cls != raw[b].cls) return raw[a].cls < raw[b].cls;
    return lexLess(keys[a].first, keys[b].first);
  });
  for (int k : order) {
    Instance inst;
    inst.id = static_cast<int>(out.instances.size());
    inst.cls = raw[k].cls;
    inst.points = std::move(raw[k].members);
    describe(inst, points);
    for (Index m : inst.points) out.instanceOf[m] = inst.id;
    out.instances.push_back(std::move(inst));
  }
  return out;
}

void describe(Instance& inst, const std::vector<Eigen::Vector3f>& points) {
  Vector3d ev;
  principalAxes(points, inst.points, inst.centroid, inst.axes, ev);
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (auto m : inst.points) {
    const Vector3d p = inst.axes.transpose() * (points[m].cast<double>() - inst.centroid);
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  inst.extent = hi - lo;
}

ClusterResult splitInstances(const ClusterResult& in, const std::vector<Eigen::Vector3f>& points,
                             const std::vector<std::pair<int, std::vector<std::size_t>>>& parts) {
  ClusterResult out = in;
  std::vector<std::vector<char>> taken(in.instances.size());
  for (const auto& [k, idx] : parts) {
    const Instance& from = in.instances.at(k);
    taken[k].resize(from.points.size(), 0);
    Instance inst;
    inst.id = static_cast<int>(out.instances.size());
    inst.cls = from.cls;
    for (std::size_t i : idx)
      if (i < from.points.size() && !taken[k][i]) taken[k][i] = 1, inst.points.push_back(from.points[i]);
    std::sort(inst.points.begin(), inst.points.end());
    describe(inst, points);
    for (auto m : inst.points) out.instanceOf[m] = inst.id;
    out.instances.push_back(std::move(inst));
  }
  for (std::size_t k = 0; k < in.instances.size(); ++k) {
    if (taken[k].empty()) continue;
    Instance& inst = out.instances[k];
    inst.points.clear();
    for (std::size_t i = 0; i < taken[k].size(); ++i)
      if (!taken[k][i]) inst.points.push_back(in.instances[k].points[i]);
    describe(inst, points);
  }
  return out;
}

ClusterResult joinInstances(const ClusterResult& in, const std::vector<Eigen::Vector3f>& points,
                            const std::vector<std::vector<int>>& groups) {
  ClusterResult out;
  out.eps = in.eps;
  out.instanceOf.assign(in.instanceOf.size(), -1);
  for (const auto& g : groups) {
    if (g.empty()) continue;
    Instance inst;
    inst.id = static_cast<int>(out.instances.size());
    inst.cls = in.instances.at(g.front()).cls;
    for (int k : g) {
      const auto& p = in.instances.at(k).points;
      inst.points.insert(inst.points.end(), p.begin(), p.end());
    }
    std::sort(inst.points.begin(), inst.points.end());
    describe(inst, points);
    for (auto m : inst.points) out.instanceOf[m] = inst.id;
    out.instances.push_back(std::move(inst));
  }
  return out;
}

}  // namespace dm::cluster
