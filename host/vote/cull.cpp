#include "cull.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

namespace dm::vote {

namespace {

// Spreads the low 21 bits of v over every third bit (Morton order).
std::uint64_t spread(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffull;
  v = (v | v << 16) & 0x1f0000ff0000ffull;
  v = (v | v << 8) & 0x100f00f00f00f00full;
  v = (v | v << 4) & 0x10c30c30c30c30c3ull;
  v = (v | v << 2) & 0x1249249249249249ull;
  return v;
}

struct Bounds {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
};

Bounds boundsOf(std::span<const iface::vec4> pts) {
  Bounds b;
  for (const auto& p : pts) {
    const double v[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) b.lo[k] = std::min(b.lo[k], v[k]), b.hi[k] = std::max(b.hi[k], v[k]);
  }
  return b;
}

// Occupied cells of edge s over a subsample of the points.
std::size_t occupied(std::span<const iface::vec4> pts, const Bounds& b, double s, std::size_t stride) {
  std::unordered_set<std::uint64_t> cells;
  for (std::size_t i = 0; i < pts.size(); i += stride) {
    const std::uint64_t x = std::uint64_t((pts[i].x - b.lo[0]) / s), y = std::uint64_t((pts[i].y - b.lo[1]) / s),
                        z = std::uint64_t((pts[i].z - b.lo[2]) / s);
    cells.insert(x | y << 21 | z << 42);
  }
  return cells.size();
}

// A cell edge giving about `target` points per occupied cell: points on surfaces fill cells as s², in volumes
// as s³; two corrections of a first guess from the bounding box, on a subsample.
double autoCell(std::span<const iface::vec4> pts, const Bounds& b, double target) {
  double extent = 1;
  for (int k = 0; k < 3; ++k) extent = std::max(extent, b.hi[k] - b.lo[k]);
  const std::size_t stride = std::max<std::size_t>(1, pts.size() / 200000);
  const double sampled = double(pts.size()) / stride;
  double s = std::max(extent / 2000, std::cbrt(extent * extent * extent * target / std::max(1.0, double(pts.size()))));
  for (int it = 0; it < 3; ++it) {
    const double perCell = sampled / std::max<std::size_t>(1, occupied(pts, b, s, stride)) * stride;
    s *= std::clamp(std::sqrt(target / perCell), 0.25, 4.0);
    s = std::max(s, extent / 2e6);  // 21 bits per axis
  }
  return s;
}

}  // namespace

PointGrid::PointGrid(std::span<const iface::vec4> pts, double cellMm) {
  order_.resize(pts.size());
  start_.push_back(0);
  if (pts.empty()) return;
  const Bounds b = boundsOf(pts);
  cellMm_ = cellMm > 0 ? cellMm : autoCell(pts, b, 1024);
  double extent = 0;
  for (int k = 0; k < 3; ++k) extent = std::max(extent, b.hi[k] - b.lo[k]);
  cellMm_ = std::max(cellMm_, extent / double(1 << 20));  // every coordinate fits 21 bits
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto cell = [&](double v, int k) { return std::uint64_t(std::floor((v - b.lo[k]) / cellMm_)); };
    keyed[i] = {spread(cell(pts[i].x, 0)) | spread(cell(pts[i].y, 1)) << 1 | spread(cell(pts[i].z, 2)) << 2,
                static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  for (std::size_t k = 0; k < keyed.size(); ++k) {
    order_[k] = keyed[k].second;
    const auto& p = pts[keyed[k].second];
    if (k == 0 || keyed[k].first != keyed[k - 1].first) {
      if (k > 0) start_.push_back(static_cast<std::uint32_t>(k));
      boxes_.push_back({{p.x, p.y, p.z}, {p.x, p.y, p.z}});
    }
    Box& box = boxes_.back();
    const float v[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; ++a) box.lo[a] = std::min(box.lo[a], v[a]), box.hi[a] = std::max(box.hi[a], v[a]);
  }
  start_.push_back(static_cast<std::uint32_t>(keyed.size()));
}

std::optional<std::pair<float, float>> depthRange(std::span<const float> depth) {
  float lo = std::numeric_limits<float>::max(), hi = 0;
  for (float d : depth)
    if (d > 0) lo = std::min(lo, d), hi = std::max(hi, d);
  if (!(hi > 0)) return std::nullopt;
  return std::make_pair(lo, hi);
}

Frustum viewFrustum(const geom::Camera& cam, const geom::Pose& pose, double r2max, const std::optional<DepthTest>& depth) {
  Frustum f;
  f.pose = pose;
  const double rmax = std::sqrt(r2max);
  // The image border, a little outside the outermost pixel centres, through the lens model.
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  bool ok = true;
  auto add = [&](double u, double v) {
    const auto r = cam.unproject({u, v});
    if (!r || r->head<2>().squaredNorm() > r2max) {
      ok = false;
      return;
    }
    xmin = std::min(xmin, r->x()), xmax = std::max(xmax, r->x());
    ymin = std::min(ymin, r->y()), ymax = std::max(ymax, r->y());
  };
  const double lo = -1.0, hiU = cam.width, hiV = cam.height;  // half a pixel beyond the image's edges
  const int steps = 64;
  for (int k = 0; k <= steps; ++k) {
    const double u = lo + (hiU - lo) * k / steps, v = lo + (hiV - lo) * k / steps;
    add(u, lo), add(u, hiV), add(lo, v), add(hiU, v);
  }
  if (ok) {
    // Between border samples the border may bulge out by up to a few pixels; widen by 2 % of the span and
    // four pixels.
    const double mx = 0.02 * (xmax - xmin) + 4 / cam.fx, my = 0.02 * (ymax - ymin) + 4 / cam.fy;
    f.xmin = std::max(-rmax, xmin - mx), f.xmax = std::min(rmax, xmax + mx);
    f.ymin = std::max(-rmax, ymin - my), f.ymax = std::min(rmax, ymax + my);
  } else {  // the border is beyond the model's monotonic range: only that range bounds the view
    f.xmin = f.ymin = -rmax;
    f.xmax = f.ymax = rmax;
  }
  f.zNear = 1e-6;
  f.zFar = 0;
  if (depth) {
    // |d - z| <= a + r z  =>  (d - a) / (1 + r) <= z <= (d + a) / (1 - r); with a hair of float slack.
    const double a = depth->tolAbsMm, r = depth->tolRel;
    f.zNear = std::max(1e-6, (depth->minMm - a) / (1 + r) * (1 - 1e-4) - 1e-3);
    if (r < 1) f.zFar = (depth->maxMm + a) / (1 - r) * (1 + 1e-4) + 1e-3;
  }
  return f;
}

std::uint64_t PointGrid::cull(const Frustum& f, std::uint32_t view, std::uint32_t maxTask,
                              std::vector<iface::VoteTask>& tasks) const {
  maxTask = std::max<std::uint32_t>(1, maxTask);
  const Eigen::Matrix3d& R = f.pose.R;
  const Eigen::Vector3d& t = f.pose.t;
  std::uint64_t covered = 0;
  std::uint32_t runStart = 0, runEnd = 0;  // sorted positions of the run being merged
  auto flush = [&] {
    for (std::uint32_t a = runStart; a < runEnd; a += maxTask)
      tasks.push_back({view, a, std::min(maxTask, runEnd - a), 0});
    covered += runEnd - runStart;
    runStart = runEnd = 0;
  };
  for (std::size_t c = 0; c < boxes_.size(); ++c) {
    const Box& b = boxes_[c];
    // The eight corners in the camera frame; a plane that has all of them outside culls the cell.
    bool outL = true, outR = true, outT = true, outB = true, outN = true, outF = f.zFar > 0;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d w(k & 1 ? b.hi[0] : b.lo[0], k & 2 ? b.hi[1] : b.lo[1], k & 4 ? b.hi[2] : b.lo[2]);
      const Eigen::Vector3d q = R * w + t;
      outL = outL && q.x() < f.xmin * q.z();
      outR = outR && q.x() > f.xmax * q.z();
      outT = outT && q.y() < f.ymin * q.z();
      outB = outB && q.y() > f.ymax * q.z();
      outN = outN && q.z() < f.zNear;
      outF = outF && q.z() > f.zFar;
    }
    if (outL || outR || outT || outB || outN || outF) continue;
    if (runEnd != start_[c]) {
      if (runEnd > runStart) flush();
      runStart = start_[c];
    }
    runEnd = start_[c + 1];
  }
  if (runEnd > runStart) flush();
  return covered;
}

}  // namespace dm::vote
