#include "area.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/backend.h"

namespace dm::quantify {

namespace {

iface::AreaResult integrate(Backend& backend, const iface::AreaImage& img) {
  iface::AreaQuery q;
  q.classMask = 1;
  return backend.integrate(img, q);
}

double percentileOf(std::vector<double>& v, double q) {
  const std::size_t i = static_cast<std::size_t>(q * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + i, v.end());
  return v[i];
}

}  // namespace

AreaMeasurement measureArea(Backend& backend, const cv::Mat& region, const geom::Camera& camera,
                            std::span<const float> depth, std::span<const float> sx, std::span<const float> sy,
                            std::span<const float> area, const AreaOptions& o) {
  const std::size_t n = std::size_t(camera.width) * camera.height;
  if (region.cols != camera.width || region.rows != camera.height || region.type() != CV_8UC1 || depth.size() != n ||
      sx.size() != n || sy.size() != n || area.size() != n)
    throw std::invalid_argument("measureArea: region and maps must match the camera's size");
  AreaMeasurement m;
  // The kernel runs on the region's box: no pixel outside it is in the region.
  const cv::Rect box = cv::boundingRect(region);
  if (box.empty()) return m;
  const std::size_t bn = std::size_t(box.width) * box.height;
  std::vector<std::uint16_t> raster(bn);
  std::vector<float> sxsy(bn), tiltMap(bn);
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x) {
      const std::size_t i = std::size_t(y + box.y) * camera.width + x + box.x, k = std::size_t(y) * box.width + x;
      raster[k] = region.at<uchar>(y + box.y, x + box.x) ? 1 : 0;
      sxsy[k] = sx[i] * sy[i];
      tiltMap[k] = area[i];
    }
  const iface::AreaImage tilt{std::uint32_t(box.width), std::uint32_t(box.height), tiltMap, raster, {}};
  const iface::AreaImage flat{std::uint32_t(box.width), std::uint32_t(box.height), sxsy, raster, {}};
  auto a = integrate(backend, tilt);
  const auto b = integrate(backend, flat);
  m.pixels = a.count;
  m.validPixels = a.validCount;
  if (a.count == 0) return m;
  a.minX += box.x, a.maxX += box.x, a.minY += box.y, a.maxY += box.y;
  // Pixels at depth edges have no footprint: they get the mean of the others.
  m.area.value = a.validCount ? a.sum * double(a.count) / a.validCount : 0;
  m.areaScaleMap.value = b.validCount ? b.sum * double(b.count) / b.validCount : 0;

  // Extent on the surface from the back-projected region pixels.
  std::vector<Eigen::Vector3d> pts;
  const int step = std::max(1, static_cast<int>(std::sqrt(double(a.count) / 20000.0)));
  for (int y = a.minY; y <= a.maxY; y += step)
    for (int x = a.minX; x <= a.maxX; x += step) {
      const std::size_t i = std::size_t(y) * camera.width + x;
      if (!region.at<uchar>(y, x) || !(depth[i] > 0)) continue;
      const auto r = camera.unproject({double(x), double(y)});
      if (r) pts.push_back(*r * depth[i]);
    }
  double pxSize = 0;
  if (pts.size() >= 3) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= pts.size();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Eigen::Vector3d major = es.eigenvectors().col(2), minor = es.eigenvectors().col(1);
    std::vector<double> u, v;
    for (const auto& p : pts) u.push_back((p - mean).dot(major)), v.push_back((p - mean).dot(minor));
    // 1st-99th percentile span, widened by the two percent it leaves out.
    m.length.value = (percentileOf(u, 0.99) - percentileOf(u, 0.01)) / 0.98;
    m.width.value = (percentileOf(v, 0.99) - percentileOf(v, 0.01)) / 0.98;
    m.meanDepthMm = mean.z();
    pxSize = mean.z() / std::sqrt(camera.fx * camera.fy);
  }
  m.pixelSizeMm = pxSize;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(region.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  for (const auto& c : contours) m.perimeterPx += cv::arcLength(c, true);
  const double meanFoot = m.area.value / double(a.count);  // mm² per pixel, tilt included
  const double depthRel = (o.depthSigmaBaseMm + o.depthSigmaRel * m.meanDepthMm) / std::max(1.0, m.meanDepthMm);
  const double scaleRel = std::hypot(0.005, depthRel);
  // Boundary: half a pixel all round is one perimeter-length band of 0.5 px; area scales as length squared.
  const double boundary = 0.5 * m.perimeterPx * meanFoot;
  m.area.uncertainty = 2 * std::hypot(0.5 * boundary, 2 * scaleRel * m.area.value);
  m.areaScaleMap.uncertainty = 2 * std::hypot(0.5 * boundary * m.areaScaleMap.value / std::max(1e-9, m.area.value),
                                              2 * scaleRel * m.areaScaleMap.value);
  const double edge = std::sqrt(meanFoot);
  m.length.uncertainty = 2 * std::hypot(edge, scaleRel * m.length.value);
  m.width.uncertainty = 2 * std::hypot(edge, scaleRel * m.width.value);
  return m;
}

}  // namespace dm::quantify
