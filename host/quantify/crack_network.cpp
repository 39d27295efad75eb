#include "crack_network.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <opencv2/imgproc.hpp>

#include "crack_strokes.h"
#include "skeleton.h"

namespace dm::quantify {

using Eigen::Vector3d;

namespace {

// The chains' bins (`binCells` long) that points lie beside: each point's nearest skeleton pixel, found once for the
// raster by the distance transform, within `widthCells` (a junction's points reach a few mm into every chain that
// leaves it).
class ChainBins {
 public:
  ChainBins(const Skeleton& sk, cv::Size size, double binCells) : sk_(sk), bin_(binCells) {
    cv::Mat seeds(size, CV_8U, cv::Scalar(255));
    chainOf_ = cv::Mat(size, CV_32S, cv::Scalar(-1)), indexOf_ = cv::Mat(size, CV_32S, cv::Scalar(-1));
    for (std::size_t k = 0; k < sk.chains.size(); ++k)
      for (std::size_t i = 0; i < sk.chains[k].pixels.size(); ++i) {
        const cv::Point p = sk.chains[k].pixels[i];
        seeds.at<uchar>(p) = 0, chainOf_.at<int>(p) = static_cast<int>(k), indexOf_.at<int>(p) = static_cast<int>(i);
      }
    cv::distanceTransform(seeds, dist_, label_, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    for (int y = 0; y < seeds.rows; ++y)
      for (int x = 0; x < seeds.cols; ++x)
        if (!seeds.at<uchar>(y, x)) {
          const int l = label_.at<int>(y, x);
          if (l >= static_cast<int>(pixelOfLabel_.size())) pixelOfLabel_.resize(l + 1, cv::Point(-1, -1));
          pixelOfLabel_[l] = cv::Point(x, y);
        }
  }
  int bins(std::size_t chain) const { return static_cast<int>(std::ceil(sk_.chains[chain].pixels.size() / bin_)); }
  // The skeleton pixel nearest `q` (a raster cell) within `widthCells`, as (x, y); x < 0 for none.
  cv::Point nearest(cv::Point q, double widthCells) const {
    if (q.x < 0 || q.y < 0 || q.x >= dist_.cols || q.y >= dist_.rows || dist_.at<float>(q) > widthCells) return {-1, -1};
    const int l = label_.at<int>(q);
    if (l < 0 || l >= static_cast<int>(pixelOfLabel_.size())) return {-1, -1};
    return pixelOfLabel_[l];
  }
  int chainNear(cv::Point q, double widthCells) const {
    const cv::Point p = nearest(q, widthCells);
    return p.x < 0 ? -1 : chainOf_.at<int>(p);
  }
  // Per chain, how many of its bins `pts` (raster cells) lie beside; with `away`, only where they are at least
  // `skip` pixels along it from a junction its ends meet (whose points reach into every arm).
  std::vector<int> covered(const std::vector<cv::Point>& pts, double widthCells, const Strokes* away = nullptr, int skip = 0) const {
    std::vector<std::set<int>> hit(sk_.chains.size());
    for (const auto& q : pts) {
      const cv::Point p = nearest(q, widthCells);
      if (p.x < 0) continue;
      const int k = chainOf_.at<int>(p), i = indexOf_.at<int>(p), n = static_cast<int>(sk_.chains[k].pixels.size());
      if (away && ((away->endAtJunction[k][0] && i < skip) || (away->endAtJunction[k][1] && i >= n - skip))) continue;
      hit[k].insert(static_cast<int>(i / bin_));
    }
    std::vector<int> out(hit.size());
    for (std::size_t k = 0; k < hit.size(); ++k) out[k] = static_cast<int>(hit[k].size());
    return out;
  }

 private:
  const Skeleton& sk_;
  double bin_;
  cv::Mat chainOf_, indexOf_, dist_, label_;
  std::vector<cv::Point> pixelOfLabel_;
};

// Fills the holes of `band` (background pieces, 4-connected, that do not reach its border) of at most `maxArea` cells;
// how many it filled.
int fillHoles(cv::Mat& band, double maxArea) {
  cv::Mat holes, stats, centroids;
  const int n = cv::connectedComponentsWithStats(band == 0, holes, stats, centroids, 4, CV_32S);
  std::vector<char> fill(n, 0);
  int filled = 0;
  for (int i = 1; i < n; ++i) {
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const bool inside = x > 0 && y > 0 && x + w < band.cols && y + h < band.rows;
    if (inside && stats.at<int>(i, cv::CC_STAT_AREA) <= maxArea) fill[i] = 1, ++filled;
  }
  if (filled == 0) return 0;
  for (int y = 0; y < band.rows; ++y) {
    const int* l = holes.ptr<int>(y);
    std::uint8_t* b = band.ptr<std::uint8_t>(y);
    for (int x = 0; x < band.cols; ++x)
      if (fill[l[x]]) b[x] = 255;
  }
  return filled;
}

// A network's band as the strokes are found on it: its skeleton, its distance transform and its median width along
// the skeleton (cells), its pinholes filled first. Where a branch leaves its crack at a shallow angle, the two arms'
// masks part a little before their centre lines do, and the band holds a hole there that the thinning turns into a
// loop: the junction becomes two, one arm's direction is taken round the loop and the arms are paired wrongly
// (abutment 110: a crack's far half measured with its branch). A hole no larger than a square of half the band's
// width is such a gap. Larger ones stay: a speck of mask bridging the two a little after they parted leaves a sliver
// that, filled, would make the arms one band far past the junction (crack_trace_test); cracks enclosing a piece of
// concrete leave holes many widths across. None where the band has no skeleton.
struct BandShape {
  Skeleton skeleton;
  cv::Mat dist;
  double widthCells = 0;
};
std::optional<BandShape> bandShape(cv::Mat& band) {
  BandShape b;
  auto measure = [&] {
    b.skeleton = skeletonize(band, 1.5);
    if (b.skeleton.chains.empty()) return false;
    cv::distanceTransform(band, b.dist, cv::DIST_L2, 3);
    std::vector<float> widths;
    for (const auto& c : b.skeleton.chains)
      for (const auto& p : c.pixels) widths.push_back(2 * b.dist.at<float>(p));
    std::nth_element(widths.begin(), widths.begin() + widths.size() / 2, widths.end());
    b.widthCells = widths[widths.size() / 2];
    return true;
  };
  if (!measure()) return std::nullopt;
  if (fillHoles(band, 0.25 * b.widthCells * b.widthCells) > 0 && !measure()) return std::nullopt;
  return b;
}

// The members' kept cells on one raster of `cell` (the finest member's) on `plane` (the first member's): each cell a
// square of its own size, the whole closed by a few cells (the vote leaves ragged edges and pinholes). `origin`: the
// raster's cell (0, 0) in cells on the plane. Empty when nothing is kept or the extent is not a crack's.
cv::Mat networkBand(const std::vector<NetworkMember>& members, const TracePlane& plane, double cell, double tau,
                    cv::Point& origin, std::vector<int>& cellsOf) {
  std::vector<std::vector<cv::Point2d>> at(members.size());
  cellsOf.assign(members.size(), 0);
  cv::Point2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (std::size_t m = 0; m < members.size(); ++m) {
    std::vector<TraceCell> found;
    if (!members[m].kept) found = members[m].trace->keptCells(tau);
    for (const auto& c : members[m].kept ? *members[m].kept : found) {
      const Vector3d d = c.world - plane.origin;
      const cv::Point2d p(d.dot(plane.u) / cell, d.dot(plane.v) / cell);
      at[m].push_back(p);
      lo.x = std::min(lo.x, p.x), lo.y = std::min(lo.y, p.y), hi.x = std::max(hi.x, p.x), hi.y = std::max(hi.y, p.y);
      ++cellsOf[m];
    }
  }
  if (!(hi.x >= lo.x)) return {};
  const int pad = 6;
  origin = cv::Point(static_cast<int>(std::floor(lo.x)) - pad, static_cast<int>(std::floor(lo.y)) - pad);
  const double w = std::ceil(hi.x) - origin.x + pad + 1, h = std::ceil(hi.y) - origin.y + pad + 1;
  if (w * h > 64e6) return {};
  cv::Mat band = cv::Mat::zeros(static_cast<int>(h), static_cast<int>(w), CV_8U);
  for (std::size_t m = 0; m < members.size(); ++m) {
    const int k = std::max(1, static_cast<int>(std::lround(members[m].trace->cellMm() / cell)));
    for (const auto& p : at[m]) {
      const cv::Rect r(static_cast<int>(std::floor(p.x)) - origin.x - k / 2, static_cast<int>(std::floor(p.y)) - origin.y - k / 2, k, k);
      band(r & cv::Rect(0, 0, band.cols, band.rows)).setTo(255);
    }
  }
  cv::morphologyEx(band, band, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  return band;
}

// Strokes of a network's skeleton measured as one crack: their chains smoothed as an image skeleton's, the steps
// across the junctions they pass, and at each free end the band's radius there (a skeleton stops at the centre of
// the last disc the band holds, that far short of its tip); the band's median width along them.
class StrokeMeasure {
 public:
  // `pieceOf`: the band's connected pieces (labels); `dist`: its distance transform.
  StrokeMeasure(const Skeleton& sk, const Strokes& st, const cv::Mat& pieceOf, const cv::Mat& dist, const TracePlane& plane,
                cv::Point origin, double cell, int span)
      : sk_(sk), st_(st), plane_(plane), origin_(origin), cell_(cell), span_(span), deg_(sk.nodes.size(), 0), dist_(dist),
        pieceOf_(pieceOf) {
    lengths_ = chainLengths(sk, cell, &smoothed_);
    // A node's degree over the strokes' chains: a chain inside a junction (the thinning's knot where a ragged band
    // ends) does not keep a stroke's end from being free.
    for (std::size_t k = 0; k < sk.chains.size(); ++k)
      if (const auto& c = sk.chains[k]; c.nodeA >= 0 && c.nodeB >= 0 && st.strokeOf[k] >= 0) ++deg_[c.nodeA], ++deg_[c.nodeB];
  }
  TraceLength operator()(const std::vector<int>& strokes) const {
    TraceLength t;
    t.cellMm = cell_;
    std::vector<float> widths;
    std::set<int> pieces;
    const int every = std::max(1, static_cast<int>(std::lround(1 / cell_)));
    for (int s : strokes) t.length += (st_.throughCells[s] + st_.branchCells[s]) * cell_;
    for (std::size_t k = 0; k < sk_.chains.size(); ++k) {
      if (st_.strokeOf[k] < 0 || std::find(strokes.begin(), strokes.end(), st_.strokeOf[k]) == strokes.end()) continue;
      const auto& c = sk_.chains[k];
      const auto& sm = smoothed_[k];
      t.length += lengths_[k];
      pieces.insert(pieceOf_.at<int>(c.pixels.front()));
      for (const auto& p : c.pixels) widths.push_back(2 * dist_.at<float>(p));
      for (std::size_t i = 0; i < sm.size(); i += every) t.line.push_back(world(sm[i]));
      for (int end = 0; end < 2; ++end) {
        const int node = end == 0 ? c.nodeA : c.nodeB;
        if (node < 0 || deg_[node] != 1 || sm.empty()) continue;
        TraceEnd e;
        e.radiusMm = dist_.at<float>(sk_.nodes[node]) * cell_;
        e.at = world(end == 0 ? sm.front() : sm.back());
        const cv::Point2d away = -directionInto(c.pixels, end == 0, span_);
        e.outward = (away.x * plane_.u + away.y * plane_.v).normalized();
        t.length += e.radiusMm;
        t.ends.push_back(e);
      }
    }
    if (!widths.empty()) {
      std::nth_element(widths.begin(), widths.begin() + widths.size() / 2, widths.end());
      t.widthMm = widths[widths.size() / 2] * cell_;
    }
    t.pieces = static_cast<int>(pieces.size());
    t.endToEnd = farthestApart(t.ends);
    return t;
  }

 private:
  Vector3d world(const cv::Point2d& p) const {
    return plane_.origin + ((origin_.x + p.x + 0.5) * cell_) * plane_.u + ((origin_.y + p.y + 0.5) * cell_) * plane_.v;
  }
  const Skeleton& sk_;
  const Strokes& st_;
  const TracePlane& plane_;
  cv::Point origin_;
  double cell_;
  int span_;
  std::vector<int> deg_;
  const cv::Mat& dist_;
  const cv::Mat& pieceOf_;
  std::vector<double> lengths_;
  std::vector<std::vector<cv::Point2d>> smoothed_;
};

// The farthest gap (mm) across which a detached piece of the band joins a crack (issue 16's "gaps of a few cm").
constexpr double kPieceGapMm = 60;

// measureNetwork's rule for detached pieces (see there); `gapCells` the farthest gap in raster cells.
// `pieceOf`: the band's connected pieces (labels).
void giveDetachedPieces(const Skeleton& sk, const Strokes& st, const cv::Mat& pieceOf, const std::vector<std::vector<int>>& covered,
                        double widthCells, double gapCells, std::vector<int>& owner) {
  std::vector<int> pieceOfStroke(st.count, -1);
  struct End {
    cv::Point at;
    cv::Point2d into;  // the stroke's direction there, pointing into it
  };
  const int span = std::max(6, static_cast<int>(std::lround(3 * widthCells))), skip = static_cast<int>(widthCells / 2);
  std::vector<std::vector<cv::Point>> pixels(st.count);
  std::vector<std::vector<End>> ends(st.count);
  std::vector<char> claimed;  // per band piece: a stroke there was given or has a member's points along it
  for (std::size_t k = 0; k < sk.chains.size(); ++k) {
    const int s = st.strokeOf[k];
    const auto& px = sk.chains[k].pixels;
    if (s < 0 || px.empty()) continue;
    pixels[s].insert(pixels[s].end(), px.begin(), px.end());
    ends[s].push_back({px.front(), directionInto(px, true, span, skip)});
    ends[s].push_back({px.back(), directionInto(px, false, span, skip)});
    const int piece = pieceOf.at<int>(px.front());
    pieceOfStroke[s] = piece;
    if (piece >= static_cast<int>(claimed.size())) claimed.resize(piece + 1, 0);
    bool along = owner[s] >= 0;
    for (const auto& c : covered) along = along || c[s] > 0;
    claimed[piece] = claimed[piece] || along;
  }
  auto d2 = [](cv::Point a, cv::Point b) { return double((a - b).dot(a - b)); };
  auto endAt = [&](int s, cv::Point p) -> const End* {
    for (const auto& e : ends[s])
      if (d2(e.at, p) <= widthCells * widthCells) return &e;
    return nullptr;
  };
  const std::vector<int> given = owner;
  for (int s = 0; s < st.count; ++s) {
    if (given[s] >= 0 || pixels[s].empty() || claimed[pieceOfStroke[s]]) continue;
    int best = -1;
    double bestD2 = gapCells * gapCells;
    cv::Point at, to;
    for (int t = 0; t < st.count; ++t) {
      if (given[t] < 0) continue;
      for (const auto& a : pixels[s])
        for (const auto& b : pixels[t])
          if (d2(a, b) < bestD2) best = t, bestD2 = d2(a, b), at = a, to = b;
    }
    // End to end: a piece beside a crack (a parallel crack no instance claims) comes nearest mid-way along one.
    if (best < 0) continue;
    const End* mine = endAt(s, at);
    const End* theirs = endAt(best, to);
    if (!mine || !theirs) continue;
    // And in line: across a gap wider than the band, the gap runs on from the crack's end (within 45 degrees of
    // its direction there) and into the piece's, where the piece is long enough to have one (an L's arm, a crack
    // leaving sideways, stays out).
    const cv::Point2d gap(at - to);
    const double g = cv::norm(gap), cos45 = std::sqrt(0.5);
    const bool pieceHasDirection = static_cast<int>(pixels[s].size()) >= 2 * span;
    if (g > widthCells && (-theirs->into.dot(gap) < cos45 * g || (pieceHasDirection && mine->into.dot(gap) < cos45 * g)))
      continue;
    owner[s] = given[best];
  }
}

// Per member, the member it is a piece of, -1 for none: a member given no stroke (`owner`, per stroke) is a piece of
// the member whose strokes its points lie along most (`covered`, per member and stroke).
std::vector<int> piecesOfMembers(const std::vector<int>& owner, const std::vector<std::vector<int>>& covered) {
  const std::size_t nm = covered.size();
  std::vector<int> partOf(nm, -1);
  for (std::size_t m = 0; m < nm; ++m) {
    if (std::find(owner.begin(), owner.end(), static_cast<int>(m)) != owner.end()) continue;
    std::vector<int> along(nm, 0);
    for (std::size_t s = 0; s < owner.size(); ++s)
      if (owner[s] >= 0) along[owner[s]] += covered[m][s];
    const auto best = std::max_element(along.begin(), along.end());
    if (*best > 0) partOf[m] = static_cast<int>(best - along.begin());
  }
  return partOf;
}

// How much of each stroke each member's own points lie along (10 mm bins of ChainBins), per member and stroke:
// anywhere, and away from the junctions (two band widths); and the members' points on the raster.
struct MemberCoverage {
  std::vector<std::vector<int>> covered, coveredAway;
  std::vector<std::vector<cv::Point>> ownCells;
};
MemberCoverage memberCoverage(const std::vector<NetworkMember>& members, const TracePlane& plane, cv::Point origin,
                              double cell, const Skeleton& sk, const Strokes& st, const ChainBins& chainBins,
                              double widthCells) {
  const std::size_t nm = members.size();
  MemberCoverage c{std::vector<std::vector<int>>(nm, std::vector<int>(st.count, 0)), {}, std::vector<std::vector<cv::Point>>(nm)};
  c.coveredAway = c.covered;
  const int junctionReach = static_cast<int>(std::lround(2 * widthCells));
  for (std::size_t m = 0; m < nm; ++m) {
    if (!members[m].own) continue;
    auto& cells = c.ownCells[m];
    for (const auto& q : *members[m].own) {
      const Vector3d d = q.cast<double>() - plane.origin;
      cells.emplace_back(static_cast<int>(std::floor(d.dot(plane.u) / cell)) - origin.x,
                         static_cast<int>(std::floor(d.dot(plane.v) / cell)) - origin.y);
    }
    const auto perChain = chainBins.covered(cells, widthCells);
    const auto perChainAway = chainBins.covered(cells, widthCells, &st, junctionReach);
    for (std::size_t k = 0; k < sk.chains.size(); ++k)
      if (st.strokeOf[k] >= 0) c.covered[m][st.strokeOf[k]] += perChain[k], c.coveredAway[m][st.strokeOf[k]] += perChainAway[k];
  }
  return c;
}

// The member's points (its cells on the raster) that lie along stroke `s`.
std::vector<std::size_t> pointsAlong(const Strokes& st, const std::vector<cv::Point>& ownCells, const ChainBins& chainBins,
                                     double widthCells, int s) {
  std::vector<std::size_t> points;
  for (std::size_t i = 0; i < ownCells.size(); ++i)
    if (const int k = chainBins.chainNear(ownCells[i], widthCells); k >= 0 && st.strokeOf[k] == s) points.push_back(i);
  return points;
}

// Strokes no member was given that a member's points (`ownCells`, on the raster) lie along away from the junctions
// (`coveredAway`: their points reach into every arm), two bins or more: another crack the clustering gave that
// member (its branch, the crack crossing it, its T's bar), split off with the member's points along it.
std::vector<NetworkSplit> strayStrokes(const Strokes& st, const std::vector<int>& owner,
                                       const std::vector<std::vector<int>>& coveredAway,
                                       const std::vector<std::vector<cv::Point>>& ownCells, const ChainBins& chainBins,
                                       double widthCells, const StrokeMeasure& measureOf) {
  std::vector<NetworkSplit> splits;
  for (int s = 0; s < st.count; ++s) {
    if (owner[s] >= 0) continue;
    int best = -1;
    for (std::size_t m = 0; m < coveredAway.size(); ++m)
      if (coveredAway[m][s] >= 2 && (best < 0 || coveredAway[m][s] > coveredAway[best][s])) best = static_cast<int>(m);
    if (best < 0) continue;
    NetworkSplit split;
    split.member = best;
    split.points = pointsAlong(st, ownCells[best], chainBins, widthCells, s);
    split.length = measureOf({s});
    splits.push_back(std::move(split));
  }
  return splits;
}

// A member given a stroke of its own whose points also lie along another member's stroke, away from the junctions,
// over at least kJoinShare of it: the clustering gave it a branch and part of the crack the branch leaves, and the
// stroke assignment gave the crack to the other instance and the branch to this one. Those points are the crack's.
std::vector<NetworkSplit> pointsOfOthers(const Strokes& st, const std::vector<int>& owner, const std::vector<int>& bins,
                                         const std::vector<std::vector<int>>& coveredAway,
                                         const std::vector<std::vector<cv::Point>>& ownCells, const ChainBins& chainBins,
                                         double widthCells) {
  constexpr double kJoinShare = 0.3;
  std::vector<NetworkSplit> out;
  const int nm = static_cast<int>(coveredAway.size());
  for (int m = 0; m < nm; ++m) {
    if (std::find(owner.begin(), owner.end(), m) == owner.end()) continue;  // given none: piecesOfMembers joins it
    for (int s = 0; s < st.count; ++s) {
      if (owner[s] < 0 || owner[s] == m || coveredAway[m][s] < std::max(2.0, kJoinShare * bins[s])) continue;
      NetworkSplit split;
      split.member = m, split.joins = owner[s];
      split.points = pointsAlong(st, ownCells[m], chainBins, widthCells, s);
      if (!split.points.empty()) out.push_back(std::move(split));
    }
  }
  return out;
}

// Whether some view that detected a member saw past each free end of the network's lengths: where none did, the
// crack may run on beyond what was surveyed, and its length is a lower bound.
void markOpenEnds(const std::vector<NetworkMember>& members, NetworkLengths& out) {
  auto mark = [&](TraceLength& t) {
    for (auto& e : t.ends) {
      const Vector3d past = e.at + e.outward * (e.radiusMm + CrackTrace::kPastEndMm);
      e.inSight = std::any_of(members.begin(), members.end(), [&](const NetworkMember& m) { return m.trace->seesPast(past); });
    }
  };
  for (auto& l : out.lengths) mark(l);
  for (auto& sp : out.splits) mark(sp.length);
}

}  // namespace

NetworkLengths measureNetwork(const std::vector<NetworkMember>& members, double tau) {
  NetworkLengths out;
  const std::size_t nm = members.size();
  out.lengths.resize(nm);
  out.partOf.assign(nm, -1);
  if (nm == 0) return out;
  const TracePlane& plane = members.front().trace->plane();
  double cell = members.front().trace->cellMm();
  for (const auto& m : members) cell = std::min(cell, m.trace->cellMm());
  for (std::size_t m = 0; m < nm; ++m) out.lengths[m].cellMm = cell, out.lengths[m].views = members[m].trace->views();
  cv::Point origin;
  std::vector<int> cellsOf;
  cv::Mat band = networkBand(members, plane, cell, tau, origin, cellsOf);
  for (std::size_t m = 0; m < nm; ++m) out.lengths[m].cells = cellsOf[m];
  if (band.empty()) return out;
  const auto shape = bandShape(band);
  if (!shape) return out;
  const auto& [sk, dist, widthCells] = *shape;
  const int span = std::max(6, static_cast<int>(std::lround(1.5 * widthCells)));
  // Arms' directions over 50 mm beyond the junction's reach: on the generator's crack groups (25 branch pairs over
  // 13 scenes) the chord to 24 mm paired two branches with half their crack, the chord to 60 mm none.
  const Strokes st = strokesOf(sk, span, static_cast<int>(std::lround(50 / cell)), 45, &dist);

  // How much of each stroke each member's own points lie along, in 10 mm bins.
  const ChainBins chainBins(sk, band.size(), 10 / cell);
  std::vector<int> bins(st.count, 0);
  for (std::size_t k = 0; k < sk.chains.size(); ++k)
    if (st.strokeOf[k] >= 0) bins[st.strokeOf[k]] += chainBins.bins(k);
  const auto [covered, coveredAway, ownCells] = memberCoverage(members, plane, origin, cell, sk, st, chainBins, widthCells);
  std::vector<int> owner = assignStrokes(st, covered, bins);
  // A lone trace whose points lie along none (or that has none) is measured whole.
  if (nm == 1 && std::none_of(owner.begin(), owner.end(), [](int o) { return o >= 0; })) owner.assign(st.count, 0);
  out.partOf = piecesOfMembers(owner, covered);

  // A crack's piece beyond a gap in the band (where the vote kept too few of its points): a part of the band that
  // holds no stroke any member was given or any member's points lie along. It goes to the member given the stroke
  // it faces end to end across at most kPieceGapMm: the band is the members' traces, so it is that crack seen in
  // the views where its points were not kept. A stroke joined to the others (a T's bar, a crossing crack no
  // instance claims) stays out, as does a piece farther off or beside a crack.
  cv::Mat pieceOf;  // the band's connected pieces
  cv::connectedComponents(band, pieceOf, 8, CV_32S);
  giveDetachedPieces(sk, st, pieceOf, covered, widthCells, kPieceGapMm / cell, owner);

  const StrokeMeasure measureOf(sk, st, pieceOf, dist, plane, origin, cell, span);
  auto strokesOwnedBy = [&](int m) {
    std::vector<int> mine;
    for (int s = 0; s < st.count; ++s)
      if (owner[s] == m) mine.push_back(s);
    return mine;
  };
  for (std::size_t m = 0; m < nm; ++m) {
    const int views = out.lengths[m].views, cells = out.lengths[m].cells;
    out.lengths[m] = measureOf(strokesOwnedBy(static_cast<int>(m)));
    out.lengths[m].views = views, out.lengths[m].cells = cells;
  }
  out.splits = strayStrokes(st, owner, coveredAway, ownCells, chainBins, widthCells, measureOf);
  for (auto& sp : out.splits) sp.length.views = out.lengths[sp.member].views;
  markOpenEnds(members, out);
  for (auto& sp : pointsOfOthers(st, owner, bins, coveredAway, ownCells, chainBins, widthCells)) out.splits.push_back(std::move(sp));
  return out;
}

}  // namespace dm::quantify
