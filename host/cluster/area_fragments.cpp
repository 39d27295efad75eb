#include "area_fragments.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "core/classes.h"
#include "plane_raster.h"

namespace dm::cluster {

namespace {

using Eigen::Vector3d;

// A defect's outline on its own plane: its plane raster's covered cells, grown by kFragmentGapMm, holes filled.
class Outline {
 public:
  Outline(const Instance& host, const std::vector<Eigen::Vector3f>& points, double voxelMm)
      : origin_(host.centroid), u_(host.axes.col(0)), v_(host.axes.col(1)) {
    const PlaneRaster r = planeRaster(points, &host.points, origin_, u_, v_, voxelMm);
    if (r.counts.empty()) return;
    cell_ = r.cell, u0_ = r.u0, v0_ = r.v0;
    const int reach = static_cast<int>(std::ceil(kFragmentGapMm / cell_));
    pad_ = reach + 2;
    cv::copyMakeBorder(r.covered(), mask_, pad_, pad_, pad_, pad_, cv::BORDER_CONSTANT, 0);
    cv::dilate(mask_, mask_, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * reach + 1, 2 * reach + 1}));
    cv::Mat outside = mask_.clone();  // what the border reaches without crossing the outline: the rest is inside
    cv::floodFill(outside, cv::Point(0, 0), 128);
    mask_.setTo(255, outside == 0);
  }
  bool inside(const Eigen::Vector3f& p) const {
    if (mask_.empty()) return false;
    const Vector3d d = p.cast<double>() - origin_;
    const int x = static_cast<int>(std::floor((d.dot(u_) - u0_) / cell_)) + pad_;
    const int y = static_cast<int>(std::floor((d.dot(v_) - v0_) / cell_)) + pad_;
    return x >= 0 && y >= 0 && x < mask_.cols && y < mask_.rows && mask_.at<uchar>(y, x);
  }

 private:
  Vector3d origin_, u_, v_;
  double cell_ = 1, u0_ = 0, v0_ = 0;
  int pad_ = 0;
  cv::Mat mask_;
};

// Whether `f` may lie on `h`: the same area class, `h` the larger, their planes within 30 degrees and `f` near
// `h`'s plane and within its extent (and the gap) along its axes.
bool candidate(const Instance& f, const Instance& h) {
  if (f.cls != h.cls || f.cls < 0 || f.cls >= kClassCount || isLineClass(f.cls) || f.points.empty()) return false;
  if (static_cast<double>(h.points.size()) < kFragmentSizeRatio * f.points.size()) return false;
  const Vector3d n = h.axes.col(2), d = f.centroid - h.centroid;
  if (std::abs(n.dot(f.axes.col(2))) < std::cos(30 * M_PI / 180)) return false;
  if (std::abs(n.dot(d)) > 20 + 0.5 * h.extent(2)) return false;
  for (int a = 0; a < 2; ++a)
    if (std::abs(h.axes.col(a).dot(d)) > 0.5 * h.extent(a) + kFragmentGapMm) return false;
  return true;
}

}  // namespace

ClusterResult joinAreaFragments(const ClusterResult& in, const std::vector<Eigen::Vector3f>& points, double voxelMm,
                                int* joined) {
  const int n = static_cast<int>(in.instances.size());
  std::vector<int> hostOf(n, -1);
  std::map<int, Outline> outlines;
  for (int f = 0; f < n; ++f) {
    const Instance& frag = in.instances[f];
    for (int h = 0; h < n; ++h) {
      const Instance& host = in.instances[h];
      if (h == f || !candidate(frag, host)) continue;
      if (hostOf[f] >= 0 && in.instances[hostOf[f]].points.size() >= host.points.size()) continue;  // the largest host
      const Outline& o = outlines.try_emplace(h, host, points, voxelMm).first->second;
      const auto on = std::count_if(frag.points.begin(), frag.points.end(), [&](std::uint32_t p) { return o.inside(points[p]); });
      if (static_cast<double>(on) >= kFragmentInsideShare * frag.points.size()) hostOf[f] = h;
    }
  }
  // A host that is itself a fragment passes its fragments on (hosts are larger: no cycle).
  auto root = [&](int i) {
    while (hostOf[i] >= 0) i = hostOf[i];
    return i;
  };
  std::map<int, std::vector<int>> groups;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    groups[root(i)].push_back(i);
    count += hostOf[i] >= 0;
  }
  if (joined) *joined = count;
  if (count == 0) return in;
  std::vector<std::vector<int>> ordered;
  for (auto& [r, g] : groups) ordered.push_back(std::move(g));
  auto first = [&](const std::vector<int>& g) {
    std::uint32_t m = UINT32_MAX;
    for (int k : g) m = std::min(m, in.instances[k].points.front());
    return std::pair{in.instances[g.front()].cls, m};
  };
  std::sort(ordered.begin(), ordered.end(), [&](const auto& a, const auto& b) { return first(a) < first(b); });
  return joinInstances(in, points, ordered);
}

}  // namespace dm::cluster
