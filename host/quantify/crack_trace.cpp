#include "crack_trace.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <opencv2/imgproc.hpp>

#include "cluster/union_find.h"
#include "skeleton.h"

namespace dm::quantify {

using Eigen::Vector3d;

namespace {

std::int64_t key(int a, int b) { return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b); }
int keyA(std::int64_t k) { return static_cast<int>(k >> 32); }
int keyB(std::int64_t k) { return static_cast<int>(static_cast<std::int32_t>(k & 0xffffffff)); }

// A pixel whose depth is this far off the plane is on another surface (an edge, a step) and not laid.
double offPlaneTolerance(double z) { return 20 + 0.03 * z; }

}  // namespace

TracePlane tracePlane(const Vector3d& centroid, const Eigen::Matrix3d& axes, const Vector3d& extent, const Vector3d& towardCameras) {
  TracePlane p;
  p.origin = centroid;
  p.u = axes.col(0).normalized();
  Vector3d n = axes.col(2);
  const Vector3d c = towardCameras.norm() > 0 ? towardCameras.normalized() : Vector3d(axes.col(2));
  if (!(extent(1) > 2 * extent(2)) && std::abs(axes.col(1).dot(c)) > std::abs(axes.col(2).dot(c))) n = axes.col(1);
  n = (n - n.dot(p.u) * p.u).normalized();
  if (n.dot(c) < 0) n = -n;
  p.normal = n;
  p.v = n.cross(p.u).normalized();
  return p;
}

CrackTrace::CrackTrace(const TracePlane& plane, double cellMm) : plane_(plane), cell_(cellMm) {
  if (!(cellMm > 0)) throw std::invalid_argument("crack trace: the cell must be > 0 mm");
}

void CrackTrace::addView(int frame, const cv::Mat& region, std::span<const float> depth, std::span<const iface::vec2> rays,
                         const geom::Camera& cam, const geom::Pose& pose) {
  CV_Assert(region.type() == CV_8UC1 && region.cols == cam.width && region.rows == cam.height);
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  if ((!depth.empty() && depth.size() != n) || rays.size() != n)
    throw std::invalid_argument("crack trace: depth or rays not of the camera's size");
  const bool hasDepth = !depth.empty();  // a view without depth lays every pixel on the plane
  const cv::Rect box = cv::boundingRect(region);
  if (box.empty()) return;
  // The plane in the camera frame: n . X = d.
  const Vector3d nc = pose.R * plane_.normal, oc = pose.apply(plane_.origin);
  const double d = nc.dot(oc);
  const Eigen::Matrix3d Rt = pose.R.transpose();
  const Vector3d centre = pose.center();
  std::vector<cv::Point> cells;
  for (int y = box.y; y < box.y + box.height; ++y) {
    const uchar* r = region.ptr<uchar>(y);
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!r[x]) continue;
      const std::size_t i = static_cast<std::size_t>(y) * cam.width + x;
      const iface::vec2 ray = rays[i];
      if (!std::isfinite(ray.x) || !std::isfinite(ray.y)) continue;
      const Vector3d dir(ray.x, ray.y, 1.0);
      const double den = nc.dot(dir);
      if (!(std::abs(den) > 1e-9)) continue;
      const double z = d / den;  // the ray's depth where it meets the plane
      if (!(z > 0)) continue;
      if (hasDepth && depth[i] > 0 && std::abs(depth[i] - z) > offPlaneTolerance(z)) continue;
      const Vector3d w = centre + Rt * (z * dir) - plane_.origin;
      cells.emplace_back(static_cast<int>(std::floor(w.dot(plane_.u) / cell_)),
                         static_cast<int>(std::floor(w.dot(plane_.v) / cell_)));
    }
  }
  if (cells.empty()) return;
  // On a raster of its own, closed by one cell: where a pixel's footprint is larger than a cell (an oblique or
  // a farther view) its pixels leave holes between them.
  cv::Rect cb = cv::boundingRect(cells);
  cb = cv::Rect(cb.x - 2, cb.y - 2, cb.width + 4, cb.height + 4);
  if (static_cast<double>(cb.width) * cb.height > 64e6) return;  // not a crack-like extent
  cv::Mat raster = cv::Mat::zeros(cb.height, cb.width, CV_8U);
  for (const auto& c : cells) raster.at<uchar>(c.y - cb.y, c.x - cb.x) = 255;
  cv::morphologyEx(raster, raster, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  View v;
  v.frame = frame;
  v.camera = cam;
  v.pose = pose;
  v.maxRadius2 = cam.maxRadius2();
  for (int y = 0; y < raster.rows; ++y) {
    const uchar* r = raster.ptr<uchar>(y);
    for (int x = 0; x < raster.cols; ++x)
      if (r[x]) v.cells.push_back(key(x + cb.x, y + cb.y));
  }
  std::sort(v.cells.begin(), v.cells.end());
  // A coarse copy of the depth, about 240 samples across, for the test that a cell is in this view's sight.
  v.stride = std::max(1, cam.width / 240);
  v.coarseDepth.create((cam.height + v.stride - 1) / v.stride, (cam.width + v.stride - 1) / v.stride, CV_32F);
  for (int y = 0; y < v.coarseDepth.rows; ++y)
    for (int x = 0; x < v.coarseDepth.cols; ++x)
      v.coarseDepth.at<float>(y, x) = hasDepth ? depth[static_cast<std::size_t>(y * v.stride) * cam.width + x * v.stride] : 0.0f;
  views_.push_back(std::move(v));
}

bool CrackTrace::sees(const View& v, const Vector3d& world) const {
  const Vector3d pc = v.pose.apply(world);
  if (!(pc.z() > 0) || (pc.x() * pc.x() + pc.y() * pc.y()) / (pc.z() * pc.z()) > v.maxRadius2) return false;
  const auto px = v.camera.project(pc);
  if (!px || !v.camera.inside(*px, 2)) return false;
  const int x = std::clamp(static_cast<int>(std::lround(px->x() / v.stride)), 0, v.coarseDepth.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(px->y() / v.stride)), 0, v.coarseDepth.rows - 1);
  const float dz = v.coarseDepth.at<float>(y, x);
  return !(dz > 0) || std::abs(dz - pc.z()) <= offPlaneTolerance(pc.z()) + 10;
}

std::vector<TraceCell> CrackTrace::keptCells(double tau) const {
  std::vector<std::int64_t> all;
  for (const auto& v : views_) all.insert(all.end(), v.cells.begin(), v.cells.end());
  std::sort(all.begin(), all.end());
  // Runs of equal keys: a cell's hits are its run's length (each view lists a cell once).
  std::vector<TraceCell> keep;
  for (std::size_t i = 0; i < all.size();) {
    std::size_t j = i;
    while (j < all.size() && all[j] == all[i]) ++j;
    TraceCell c;
    c.key = all[i];
    c.hits = static_cast<int>(j - i);
    i = j;
    if (std::binary_search(excluded_.begin(), excluded_.end(), c.key)) continue;
    c.world = onPlane((keyA(c.key) + 0.5) * cell_, (keyB(c.key) + 0.5) * cell_);
    c.seen = c.hits;
    if (c.hits < static_cast<int>(views_.size())) {
      c.seen = 0;
      for (const auto& v : views_)
        if (std::binary_search(v.cells.begin(), v.cells.end(), c.key) || sees(v, c.world)) ++c.seen;
    }
    if (c.hits >= tau * c.seen) keep.push_back(c);
  }
  return keep;
}

cv::Mat CrackTrace::kept(double tau, double& u0, double& v0) const {
  const auto keep = keptCells(tau);
  if (keep.empty()) return {};
  int a0 = keyA(keep.front().key), a1 = a0, b0 = keyB(keep.front().key), b1 = b0;
  for (const auto& c : keep)
    a0 = std::min(a0, keyA(c.key)), a1 = std::max(a1, keyA(c.key)), b0 = std::min(b0, keyB(c.key)), b1 = std::max(b1, keyB(c.key));
  const int pad = 4;
  if (static_cast<double>(a1 - a0 + 1 + 2 * pad) * (b1 - b0 + 1 + 2 * pad) > 64e6) return {};
  cv::Mat r = cv::Mat::zeros(b1 - b0 + 1 + 2 * pad, a1 - a0 + 1 + 2 * pad, CV_8U);
  for (const auto& c : keep) r.at<uchar>(keyB(c.key) - b0 + pad, keyA(c.key) - a0 + pad) = 255;
  u0 = (a0 - pad) * cell_, v0 = (b0 - pad) * cell_;
  return r;
}

void CrackTrace::exclude(std::vector<std::int64_t> keys) {
  excluded_.insert(excluded_.end(), keys.begin(), keys.end());
  std::sort(excluded_.begin(), excluded_.end());
  excluded_.erase(std::unique(excluded_.begin(), excluded_.end()), excluded_.end());
}

std::vector<Eigen::Vector3f> CrackTrace::keptPoints(double tau, int step) const {
  std::vector<Eigen::Vector3f> out;
  double u0 = 0, v0 = 0;
  const cv::Mat k = kept(tau, u0, v0);
  step = std::max(1, step);
  for (int y = 0; y < k.rows; y += step)
    for (int x = 0; x < k.cols; x += step)
      if (k.at<uchar>(y, x))
        out.push_back(onPlane(u0 + (x + 0.5) * cell_, v0 + (y + 0.5) * cell_).cast<float>());
  return out;
}

bool CrackTrace::hasFrame(int frame) const {
  return std::any_of(views_.begin(), views_.end(), [&](const View& v) { return v.frame == frame; });
}

namespace {

// A chain's direction at one end, pointing into the chain, over about `span` cells.
cv::Point2d directionInto(const std::vector<cv::Point>& px, bool atStart, int span) {
  const int n = static_cast<int>(px.size());
  if (n < 2) return {0, 0};
  const int m = std::min(n - 1, span);
  const cv::Point2d d = atStart ? cv::Point2d(px[m] - px[0]) : cv::Point2d(px[n - 1 - m] - px[n - 1]);
  const double l = cv::norm(d);
  return l > 0 ? d / l : cv::Point2d(0, 0);
}

// The chains the crack's own points (`own`: raster cells) lie along, on at least 30 % of each in 10 mm stretches
// (`binCells`), within `widthCells` of it: a junction's points reach a few mm into every chain that leaves it.
std::vector<char> chainsAlong(const Skeleton& sk, cv::Size size, const std::vector<cv::Point>& own, double widthCells,
                              double binCells) {
  const std::size_t nc = sk.chains.size();
  std::vector<char> keep(nc, 0);
  if (own.empty()) return keep;
  cv::Mat seeds(size, CV_8U, cv::Scalar(255));
  cv::Mat chainOf(size, CV_32S, cv::Scalar(-1)), indexOf(size, CV_32S, cv::Scalar(-1));
  for (std::size_t k = 0; k < nc; ++k)
    for (std::size_t i = 0; i < sk.chains[k].pixels.size(); ++i) {
      const cv::Point p = sk.chains[k].pixels[i];
      seeds.at<uchar>(p) = 0, chainOf.at<int>(p) = static_cast<int>(k), indexOf.at<int>(p) = static_cast<int>(i);
    }
  cv::Mat d, lab;
  cv::distanceTransform(seeds, d, lab, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  std::vector<cv::Point> pixelOfLabel;
  for (int y = 0; y < seeds.rows; ++y)
    for (int x = 0; x < seeds.cols; ++x)
      if (!seeds.at<uchar>(y, x)) {
        const int l = lab.at<int>(y, x);
        if (l >= static_cast<int>(pixelOfLabel.size())) pixelOfLabel.resize(l + 1, cv::Point(-1, -1));
        pixelOfLabel[l] = cv::Point(x, y);
      }
  std::vector<std::set<int>> covered(nc);
  for (const auto& q : own) {
    if (q.x < 0 || q.y < 0 || q.x >= size.width || q.y >= size.height || d.at<float>(q) > widthCells) continue;
    const int l = lab.at<int>(q);
    if (l < 0 || l >= static_cast<int>(pixelOfLabel.size()) || pixelOfLabel[l].x < 0) continue;
    const cv::Point p = pixelOfLabel[l];
    covered[chainOf.at<int>(p)].insert(static_cast<int>(indexOf.at<int>(p) / binCells));
  }
  for (std::size_t k = 0; k < nc; ++k) {
    const int bins = static_cast<int>(std::ceil(sk.chains[k].pixels.size() / binCells));
    keep[k] = !covered[k].empty() && covered[k].size() >= 0.3 * bins;
  }
  return keep;
}

// From the chains `keep` on through each junction along the chain that continues one within 30 degrees (directions
// over `span` cells); a branch that leaves at a junction (a T's bar, another crack of the network that no instance
// of its own claims) is not taken. A junction thins into a few nodes joined by chains shorter than `span`: those
// nodes are one junction, its short chains inside it, counted where two taken chains pass through it. With no
// chain to start from, every chain but those inside junctions.
void continueThroughJunctions(const Skeleton& sk, int span, std::vector<char>& keep) {
  const std::size_t nc = sk.chains.size();
  cluster::UnionFind hub(sk.nodes.size());
  std::vector<char> inner(nc, 0);
  for (std::size_t k = 0; k < nc; ++k) {
    const auto& c = sk.chains[k];
    if (c.nodeA < 0 || c.nodeB < 0 || static_cast<int>(c.pixels.size()) >= span) continue;
    if (sk.nodeDegree[c.nodeA] < 3 && sk.nodeDegree[c.nodeB] < 3) continue;
    inner[k] = 1;
    hub.unite(c.nodeA, c.nodeB);
  }
  for (std::size_t k = 0; k < nc; ++k)
    if (inner[k]) keep[k] = 0;
  if (std::none_of(keep.begin(), keep.end(), [](char c) { return c; }))
    for (std::size_t k = 0; k < nc; ++k) keep[k] = !inner[k];
  for (bool grew = true; grew;) {
    grew = false;
    for (std::size_t k = 0; k < nc; ++k) {
      if (!keep[k] || inner[k]) continue;
      for (int end = 0; end < 2; ++end) {
        const int node = end == 0 ? sk.chains[k].nodeA : sk.chains[k].nodeB;
        if (node < 0) continue;
        const cv::Point2d leaving = -directionInto(sk.chains[k].pixels, end == 0, span);
        int best = -1;
        double bestCos = std::cos(30 * M_PI / 180);
        for (std::size_t m = 0; m < nc; ++m) {
          if (keep[m] || inner[m] || m == k) continue;
          for (int e2 = 0; e2 < 2; ++e2) {
            const int n2 = e2 == 0 ? sk.chains[m].nodeA : sk.chains[m].nodeB;
            if (n2 < 0 || hub.find(n2) != hub.find(node)) continue;
            const double c = leaving.dot(directionInto(sk.chains[m].pixels, e2 == 0, span));
            if (c > bestCos) bestCos = c, best = static_cast<int>(m);
          }
        }
        if (best >= 0) keep[best] = 1, grew = true;
      }
    }
  }
  std::map<int, int> through;
  for (std::size_t k = 0; k < nc; ++k)
    if (keep[k])
      for (int node : {sk.chains[k].nodeA, sk.chains[k].nodeB})
        if (node >= 0) ++through[hub.find(node)];
  for (std::size_t k = 0; k < nc; ++k)
    if (inner[k] && through[hub.find(sk.chains[k].nodeA)] >= 2) keep[k] = 1;
}

// The largest distance between two of the ends (mm).
double farthestApart(const std::vector<TraceEnd>& ends) {
  double d = 0;
  for (std::size_t i = 0; i < ends.size(); ++i)
    for (std::size_t k = i + 1; k < ends.size(); ++k) d = std::max(d, (ends[i].at - ends[k].at).norm());
  return d;
}

}  // namespace

TraceLength CrackTrace::measure(double tau, const std::vector<Eigen::Vector3f>& own) const {
  TraceLength out;
  out.cellMm = cell_;
  out.views = views();
  double u0 = 0, v0 = 0;
  cv::Mat band = kept(tau, u0, v0);
  if (band.empty()) return out;
  // Closed by a few cells (the vote leaves ragged edges and pinholes), then skeletonized as an image region is.
  cv::morphologyEx(band, band, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  cv::Mat labels;
  out.pieces = cv::connectedComponents(band, labels, 8, CV_32S) - 1;
  const Skeleton sk = skeletonize(band, 1.5);
  if (sk.chains.empty()) return out;
  cv::Mat dist;
  cv::distanceTransform(band, dist, cv::DIST_L2, 3);
  std::vector<float> widths;
  for (const auto& c : sk.chains)
    for (const auto& p : c.pixels) widths.push_back(2 * dist.at<float>(p));
  std::nth_element(widths.begin(), widths.begin() + widths.size() / 2, widths.end());
  const double widthCells = widths[widths.size() / 2];
  out.widthMm = widthCells * cell_;

  // Which chains are the crack's: those its own points lie along, and their straight continuations.
  std::vector<cv::Point> ownCells;
  for (const auto& q : own) {
    const Vector3d w = q.cast<double>() - plane_.origin;
    ownCells.emplace_back(static_cast<int>(std::floor((w.dot(plane_.u) - u0) / cell_)),
                          static_cast<int>(std::floor((w.dot(plane_.v) - v0) / cell_)));
  }
  std::vector<char> keep = chainsAlong(sk, band.size(), ownCells, widthCells, 10 / cell_);
  const int span = std::max(6, static_cast<int>(std::lround(1.5 * widthCells)));
  continueThroughJunctions(sk, span, keep);

  std::vector<std::vector<cv::Point2d>> sm;
  const auto lengths = chainLengths(sk, cell_, &sm);
  std::vector<int> deg(sk.nodes.size(), 0);
  for (const auto& c : sk.chains)
    if (c.nodeA >= 0 && c.nodeB >= 0) ++deg[c.nodeA], ++deg[c.nodeB];
  const int every = std::max(1, static_cast<int>(std::lround(1 / cell_)));
  auto world = [&](const cv::Point2d& cellAt) { return onPlane(u0 + (cellAt.x + 0.5) * cell_, v0 + (cellAt.y + 0.5) * cell_); };
  for (std::size_t k = 0; k < sk.chains.size(); ++k) {
    if (!keep[k]) continue;
    out.length += lengths[k];
    for (std::size_t i = 0; i < sm[k].size(); i += every) out.line.push_back(world(sm[k][i]));
    // A skeleton stops at the centre of the last disc the band holds, its radius short of the band's tip.
    for (int end = 0; end < 2; ++end) {
      const int node = end == 0 ? sk.chains[k].nodeA : sk.chains[k].nodeB;
      if (node < 0 || deg[node] != 1 || sm[k].empty()) continue;
      TraceEnd e;
      e.radiusMm = dist.at<float>(sk.nodes[node]) * cell_;
      e.at = world(end == 0 ? sm[k].front() : sm[k].back());
      const cv::Point2d away = -directionInto(sk.chains[k].pixels, end == 0, span);
      e.outward = (away.x * plane_.u + away.y * plane_.v).normalized();
      out.length += e.radiusMm;
      out.ends.push_back(e);
    }
  }
  out.endToEnd = farthestApart(out.ends);
  out.cells = cv::countNonZero(band);
  return out;
}

namespace {

// Whether either trace leaves the point `m` along a third arm: two separate runs of its line in the ring between
// `inner` and `outer` around m. A crack crosses that ring once however it meanders; a crack and a branch that
// starts near m cross it twice.
bool thirdArm(const TraceLength& a, const TraceLength& b, const Vector3d& m, double inner, double outer) {
  for (const auto* t : {&a, &b}) {
    std::vector<Vector3d> ring;
    for (const auto& p : t->line)
      if (const double r = (p - m).norm(); r >= inner && r <= outer) ring.push_back(p);
    // Runs: points closer than 2.5 mm (the line's points are about 1 mm apart) are one.
    cluster::UnionFind uf(ring.size());
    int runs = static_cast<int>(ring.size());
    for (std::size_t i = 0; i < ring.size(); ++i)
      for (std::size_t k = i + 1; k < ring.size(); ++k)
        if ((ring[i] - ring[k]).norm() < 2.5 && uf.find(static_cast<int>(i)) != uf.find(static_cast<int>(k)))
          uf.unite(static_cast<int>(i), static_cast<int>(k)), --runs;
    if (runs > 1) return true;
  }
  return false;
}

}  // namespace

bool tracesJoin(const TraceLength& a, const TraceLength& b, double gapMm) {
  const double touch = 0.75 * (a.widthMm + b.widthMm) + 5;
  const double arm = std::max(15.0, 1.5 * (a.widthMm + b.widthMm));  // the ring a third arm is looked for in: 1.2-2x
  for (const auto& ea : a.ends)
    for (const auto& eb : b.ends) {
      const Vector3d g = eb.at - ea.at;
      const double gap = g.norm();
      const bool touching = gap <= touch && ea.outward.dot(eb.outward) <= -std::cos(30 * M_PI / 180);
      const bool facing = gap > touch && gap <= gapMm && ea.outward.dot(g / gap) >= std::cos(20 * M_PI / 180) &&
                          eb.outward.dot(-g / gap) >= std::cos(20 * M_PI / 180);
      if ((touching || facing) && !thirdArm(a, b, 0.5 * (ea.at + eb.at), 1.2 * arm + 0.5 * gap, 2 * arm + 0.5 * gap))
        return true;
    }
  return false;
}

TraceLength joinTraces(const std::vector<const TraceLength*>& pieces) {
  TraceLength out;
  if (pieces.empty()) return out;
  std::vector<TraceEnd> ends;
  std::vector<int> pieceOf;
  double widthSum = 0;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const TraceLength* p = pieces[k];
    pieceOf.insert(pieceOf.end(), p->ends.size(), static_cast<int>(k));
    out.length += p->length;
    widthSum += p->widthMm * p->length;
    out.cellMm = std::max(out.cellMm, p->cellMm);
    out.views += p->views, out.cells += p->cells, out.pieces += p->pieces;
    ends.insert(ends.end(), p->ends.begin(), p->ends.end());
    out.line.insert(out.line.end(), p->line.begin(), p->line.end());
  }
  out.widthMm = out.length > 0 ? widthSum / out.length : 0;
  // Pair the facing ends, nearest first: each pair's radii leave the length and its gap joins it.
  std::vector<char> used(ends.size(), 0);
  for (;;) {
    double best = 1e300;
    std::size_t bi = 0, bj = 0;
    for (std::size_t i = 0; i < ends.size(); ++i)
      for (std::size_t j = i + 1; j < ends.size(); ++j) {
        if (used[i] || used[j] || pieceOf[i] == pieceOf[j] || ends[i].outward.dot(ends[j].outward) > -std::cos(30 * M_PI / 180))
          continue;
        const double d = (ends[i].at - ends[j].at).norm();
        if (d < best) best = d, bi = i, bj = j;
      }
    if (best > 1e299 || static_cast<int>(std::count(used.begin(), used.end(), 1)) >= 2 * (static_cast<int>(pieces.size()) - 1)) break;
    used[bi] = used[bj] = 1;
    out.length += best - ends[bi].radiusMm - ends[bj].radiusMm;
  }
  for (std::size_t i = 0; i < ends.size(); ++i)
    if (!used[i]) out.ends.push_back(ends[i]);
  out.endToEnd = farthestApart(out.ends);
  return out;
}

}  // namespace dm::quantify
