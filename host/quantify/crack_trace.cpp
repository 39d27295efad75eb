#include "crack_trace.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "cluster/union_find.h"
#include "crack_network.h"

namespace dm::quantify {

using Eigen::Vector3d;

namespace {

std::int64_t key(int a, int b) { return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b); }
int keyA(std::int64_t k) { return static_cast<int>(k >> 32); }
int keyB(std::int64_t k) { return static_cast<int>(static_cast<std::int32_t>(k & 0xffffffff)); }

// A pixel whose depth is this far off the plane is on another surface (an edge, a step) and not laid.
double offPlaneTolerance(double z) { return 20 + 0.03 * z; }

// Whether a region is under CrackTrace::kPatchRatio times as long as it is wide: its width the largest disc it holds,
// its length its area over that width (a stretch of a crack whose mask widens somewhere only comes out shorter).
bool isPatch(const cv::Mat& raster) {
  cv::Mat dist;
  cv::distanceTransform(raster, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double widest = 0;
  cv::minMaxLoc(dist, nullptr, &widest);
  const double width = std::max(1.0, 2 * widest), length = cv::countNonZero(raster) / width;
  return length < CrackTrace::kPatchRatio * width;
}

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

CrackTrace::CrackTrace(const TracePlane& plane, double cellMm, bool line) : plane_(plane), cell_(cellMm), line_(line) {
  if (!(cellMm > 0)) throw std::invalid_argument("crack trace: the cell must be > 0 mm");
}

void CrackTrace::addView(int frame, const cv::Mat& region, std::span<const float> depth, std::span<const iface::vec2> rays,
                         const geom::Camera& cam, const geom::Pose& pose, const cv::Mat& defectBlocks) {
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
  v.patch = isPatch(raster);
  // A coarse copy of the depth, about 240 samples across, for the test that a cell is in this view's sight.
  v.stride = coarseStride(cam);
  v.coarseDepth.create((cam.height + v.stride - 1) / v.stride, (cam.width + v.stride - 1) / v.stride, CV_32F);
  for (int y = 0; y < v.coarseDepth.rows; ++y)
    for (int x = 0; x < v.coarseDepth.cols; ++x)
      v.coarseDepth.at<float>(y, x) = hasDepth ? depth[static_cast<std::size_t>(y * v.stride) * cam.width + x * v.stride] : 0.0f;
  if (line_ && !defectBlocks.empty()) {
    CV_Assert(defectBlocks.type() == CV_8UC1 && defectBlocks.size() == v.coarseDepth.size());
    v.coarseDefect = defectBlocks;  // shared with the other traces laid from this view
  }
  views_.push_back(std::move(v));
}

cv::Mat CrackTrace::defectBlocks(const cv::Mat& classes, const geom::Camera& cam) {
  CV_Assert(classes.type() == CV_16UC1 && classes.cols == cam.width && classes.rows == cam.height);
  const int stride = coarseStride(cam);
  cv::Mat blocks = cv::Mat::zeros((cam.height + stride - 1) / stride, (cam.width + stride - 1) / stride, CV_8U);
  for (int y = 0; y < classes.rows; ++y) {
    const std::uint16_t* m = classes.ptr<std::uint16_t>(y);
    uchar* c = blocks.ptr<uchar>(y / stride);
    for (int x = 0; x < classes.cols; ++x)
      if (m[x]) c[x / stride] = 255;
  }
  return blocks;
}

bool CrackTrace::seesPast(const Vector3d& world) const {
  return std::any_of(views_.begin(), views_.end(), [&](const View& v) {
    if (!sees(v, world, std::max(kPastEndMarginPx, kPastEndMarginShare * std::min(v.camera.width, v.camera.height))))
      return false;
    if (v.coarseDefect.empty()) return true;
    const auto px = v.camera.project(v.pose.apply(world));  // sees() found it inside the image
    const int x = std::clamp(static_cast<int>(std::lround(px->x())) / v.stride, 0, v.coarseDefect.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(px->y())) / v.stride, 0, v.coarseDefect.rows - 1);
    return v.coarseDefect.at<uchar>(y, x) == 0;
  });
}

bool CrackTrace::sees(const View& v, const Vector3d& world, double marginPx) const {
  const Vector3d pc = v.pose.apply(world);
  if (!(pc.z() > 0) || (pc.x() * pc.x() + pc.y() * pc.y()) / (pc.z() * pc.z()) > v.maxRadius2) return false;
  const auto px = v.camera.project(pc);
  if (!px || !v.camera.inside(*px, marginPx)) return false;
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
  const bool anyStretch = line_ && std::any_of(views_.begin(), views_.end(), [](const View& v) { return !v.patch; });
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
        if (std::binary_search(v.cells.begin(), v.cells.end(), c.key) || (!(v.patch && anyStretch) && sees(v, c.world)))
          ++c.seen;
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

double CrackTrace::keptArea(double tau) const {
  double u0 = 0, v0 = 0;
  const cv::Mat k = kept(tau, u0, v0);
  if (k.empty()) return static_cast<double>(keptCells(tau).size()) * cell_ * cell_;  // too large a raster
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(k.clone(), contours, cv::RETR_LIST, cv::CHAIN_APPROX_NONE);  // outlines and holes
  double perimeter = 0;
  for (const auto& c : contours) perimeter += cv::arcLength(c, true);
  return std::max(0.0, cv::countNonZero(k) - 0.5 * perimeter) * cell_ * cell_;
}

double CrackTrace::unseenOutline(double tau) const {
  double u0 = 0, v0 = 0;
  const cv::Mat k = kept(tau, u0, v0);
  if (k.empty()) return 0;
  cv::Mat ring;
  cv::dilate(k, ring, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
  ring &= ~k;
  std::size_t all = 0, unseen = 0;
  for (int y = 0; y < ring.rows; ++y)
    for (int x = 0; x < ring.cols; ++x) {
      if (!ring.at<uchar>(y, x)) continue;
      ++all;
      const Vector3d w = onPlane(u0 + (x + 0.5) * cell_, v0 + (y + 0.5) * cell_);
      unseen += std::none_of(views_.begin(), views_.end(), [&](const View& v) {
        return sees(v, w, std::max(kPastEndMarginPx, kPastEndMarginShare * std::min(v.camera.width, v.camera.height)));
      });
    }
  return all ? static_cast<double>(unseen) / static_cast<double>(all) : 0;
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

double farthestApart(const std::vector<TraceEnd>& ends) {
  double d = 0;
  for (std::size_t i = 0; i < ends.size(); ++i)
    for (std::size_t k = i + 1; k < ends.size(); ++k) d = std::max(d, (ends[i].at - ends[k].at).norm());
  return d;
}

bool CrackTrace::hasFrame(int frame) const {
  return std::any_of(views_.begin(), views_.end(), [&](const View& v) { return v.frame == frame; });
}


TraceLength CrackTrace::measure(double tau, const std::vector<Eigen::Vector3f>& own) const {
  return measureNetwork({{this, own.empty() ? nullptr : &own}}, tau).lengths.front();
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
