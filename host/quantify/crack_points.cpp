#include "crack_points.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "skeleton.h"

namespace dm::quantify {

PointsLength crackLengthFromPoints(const std::vector<Eigen::Vector3f>& pts, double spacing) {
  PointsLength out;
  if (pts.size() < 3 || !(spacing > 0)) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p.cast<double>();
  mean /= pts.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p.cast<double>() - mean) * (p.cast<double>() - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  const Eigen::Vector3d a = es.eigenvectors().col(2), b = es.eigenvectors().col(1);
  const double cell = 0.5 * spacing;
  out.cellMm = cell;
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  std::vector<Eigen::Vector2d> q;
  for (const auto& p : pts) {
    const Eigen::Vector3d d = p.cast<double>() - mean;
    q.emplace_back(d.dot(a), d.dot(b));
    lo[0] = std::min(lo[0], q.back().x()), hi[0] = std::max(hi[0], q.back().x());
    lo[1] = std::min(lo[1], q.back().y()), hi[1] = std::max(hi[1], q.back().y());
  }
  const int pad = 6;
  const int w = static_cast<int>(std::ceil((hi[0] - lo[0]) / cell)) + 2 * pad + 1;
  const int h = static_cast<int>(std::ceil((hi[1] - lo[1]) / cell)) + 2 * pad + 1;
  if (static_cast<double>(w) * h > 64e6) return out;  // not a crack-like extent
  cv::Mat img = cv::Mat::zeros(h, w, CV_8U);
  for (const auto& v : q)
    img.at<uchar>(static_cast<int>(std::lround((v.y() - lo[1]) / cell)) + pad, static_cast<int>(std::lround((v.x() - lo[0]) / cell)) + pad) = 255;
  // Close the gaps (points are `spacing` apart, two cells, and voting thins them further) into one band.
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {11, 11});
  cv::morphologyEx(img, img, cv::MORPH_CLOSE, k);
  cv::dilate(img, img, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  const SkeletonLength sl = skeletonLength(skeletonize(img, 1.5), cell);
  out.length = sl.length;
  out.endToEnd = sl.endToEnd;
  return out;
}

}  // namespace dm::quantify
