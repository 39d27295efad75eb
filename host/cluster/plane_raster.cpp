#include "plane_raster.h"

#include <algorithm>
#include <array>
#include <opencv2/imgproc.hpp>

namespace dm::cluster {

double PlaneRaster::area() const { return full > 0 ? points / full * cell * cell : 0; }

cv::Mat PlaneRaster::covered() const {
  cv::Mat c(counts.size(), CV_8U);
  for (int y = 0; y < counts.rows; ++y)
    for (int x = 0; x < counts.cols; ++x) c.at<uchar>(y, x) = 2 * counts.at<int>(y, x) >= full ? 255 : 0;
  // A cell inside that the lattice's beat left short is not a hole.
  cv::morphologyEx(c, c, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}), {-1, -1}, 1,
                   cv::BORDER_CONSTANT, 0);
  return c;
}

PlaneRaster planeRaster(const std::vector<Eigen::Vector3f>& points, const std::vector<std::uint32_t>* indices,
                        const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double spacingMm) {
  PlaneRaster r;
  r.cell = 2 * spacingMm;
  const std::size_t n = indices ? indices->size() : points.size();
  if (!(spacingMm > 0) || n == 0) return r.counts = cv::Mat::zeros(0, 0, CV_32S), r;
  std::vector<std::array<double, 2>> flat;
  flat.reserve(n);
  double lo0 = 1e300, lo1 = 1e300, hi0 = -1e300, hi1 = -1e300;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector3d d = points[indices ? (*indices)[k] : k].cast<double>() - origin;
    flat.push_back({d.dot(u), d.dot(v)});
    lo0 = std::min(lo0, flat.back()[0]), hi0 = std::max(hi0, flat.back()[0]);
    lo1 = std::min(lo1, flat.back()[1]), hi1 = std::max(hi1, flat.back()[1]);
  }
  while ((hi0 - lo0) / r.cell * (hi1 - lo1) / r.cell > 64e6) r.cell *= 2;
  const int w = static_cast<int>((hi0 - lo0) / r.cell) + 3, h = static_cast<int>((hi1 - lo1) / r.cell) + 3;
  r.counts = cv::Mat::zeros(h, w, CV_32S);
  r.u0 = lo0 - r.cell;
  r.v0 = lo1 - r.cell;
  for (const auto& f : flat) ++r.counts.at<int>(static_cast<int>((f[1] - lo1) / r.cell) + 1, static_cast<int>((f[0] - lo0) / r.cell) + 1);
  r.points = static_cast<double>(n);
  double innerSum = 0;
  int inner = 0, most = 1;
  for (int y = 1; y + 1 < h; ++y)
    for (int x = 1; x + 1 < w; ++x) {
      const int c = r.counts.at<int>(y, x);
      most = std::max(most, c);
      bool all = c > 0;
      for (int dy = -1; dy <= 1 && all; ++dy)
        for (int dx = -1; dx <= 1 && all; ++dx) all = r.counts.at<int>(y + dy, x + dx) > 0;
      if (all) innerSum += c, ++inner;
    }
  // The mean over the inside, not the median: points on a lattice beat against the cells (4 +- 2 a cell), and
  // only the mean over many cells is the density. Too small for an inside (a speck, a thin strip): its fullest
  // cell is the best guess of a full one.
  r.full = inner > 0 ? innerSum / inner : most;
  return r;
}

}  // namespace dm::cluster
