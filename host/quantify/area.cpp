#include "area.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <stdexcept>

#include "core/backend.h"

namespace dm::quantify {

namespace {

iface::AreaResult integrate(Backend& backend, const iface::AreaImage& img) {
  iface::AreaQuery q;
  q.classMask = 1;
  return backend.integrate(img, q);
}

constexpr double kPlaneDeparture = 0.1;  // a mapped footprint this far off the region's plane's is not the region's

double percentileOf(std::vector<double>& v, double q) {
  const std::size_t i = static_cast<std::size_t>(q * (v.size() - 1));
  std::nth_element(v.begin(), v.begin() + i, v.end());
  return v[i];
}

// The footprint of the plane n . X = h (camera frame, n unit) across the box: the pixel grid's corners
// unprojected through the lens on cells of `cell` x `cell` pixels (the footprint changes slowly across a region),
// each cell's quad on the plane shared by its pixels (mm² per pixel, per cell). nullopt where a corner's ray misses
// the plane or does not unproject.
struct PlaneFootprint {
  int cell = 1, cw = 0, ch = 0;
  std::vector<double> perPixel;  // per cell
  double at(const cv::Rect& box, int x, int y) const { return perPixel[std::size_t((y - box.y) / cell) * cw + (x - box.x) / cell]; }
};
std::optional<PlaneFootprint> planeFootprint(const cv::Rect& box, const geom::Camera& cam, const Eigen::Vector3d& n, double h) {
  PlaneFootprint f;
  f.cell = std::max(1, static_cast<int>(std::ceil(std::max(box.width, box.height) / 256.0)));
  f.cw = (box.width + f.cell - 1) / f.cell, f.ch = (box.height + f.cell - 1) / f.cell;
  std::vector<Eigen::Vector3d> corner(std::size_t(f.cw + 1) * (f.ch + 1));
  for (int j = 0; j <= f.ch; ++j)
    for (int i = 0; i <= f.cw; ++i) {
      const auto r = cam.unproject({box.x + i * f.cell - 0.5, box.y + j * f.cell - 0.5});
      if (!r) return std::nullopt;
      const double nr = n.dot(*r);
      if (!(std::abs(nr) > 1e-9) || !(h / nr > 0)) return std::nullopt;
      corner[std::size_t(j) * (f.cw + 1) + i] = *r * (h / nr);
    }
  f.perPixel.resize(std::size_t(f.cw) * f.ch);
  for (int j = 0; j < f.ch; ++j)
    for (int i = 0; i < f.cw; ++i) {
      const auto& a = corner[std::size_t(j) * (f.cw + 1) + i];
      const auto& b = corner[std::size_t(j) * (f.cw + 1) + i + 1];
      const auto& c = corner[std::size_t(j + 1) * (f.cw + 1) + i];
      const auto& d = corner[std::size_t(j + 1) * (f.cw + 1) + i + 1];
      f.perPixel[std::size_t(j) * f.cw + i] = 0.5 * ((b - a).cross(c - a).norm() + (b - d).cross(c - d).norm()) / double(f.cell * f.cell);
    }
  return f;
}

// The points' mean and principal axes (eigenvectors of their scatter, smallest variance first).
struct Principal {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
};
Principal principal(const std::vector<const Eigen::Vector3d*>& pts) {
  Principal p;
  for (const auto* x : pts) p.mean += *x;
  p.mean /= double(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto* x : pts) cov += (*x - p.mean) * (*x - p.mean).transpose();
  p.es.compute(cov);
  return p;
}

// The plane of points with principal axes `p`: its normal the least-variance axis, its RMS over the `n` points.
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(), mean = Eigen::Vector3d::Zero();
  double rms = INFINITY;
  std::size_t points = 0;
};
PlaneFit planeOf(const Principal& p, std::size_t n) {
  return {p.es.eigenvectors().col(0), p.mean, std::sqrt(std::max(0.0, p.es.eigenvalues()(0)) / double(n)), n};
}

// The plane through `pts` (principal axes `all`) by least squares, refitted once without the points beyond three
// robust sigmas of it (a depth edge's smear, a bolt head); its RMS over the points kept.
PlaneFit fitPlane(const std::vector<const Eigen::Vector3d*>& pts, const Principal& all) {
  PlaneFit f = planeOf(all, pts.size());
  std::vector<double> res;
  for (const auto* x : pts) res.push_back(std::abs((*x - f.mean).dot(f.normal)));
  std::vector<double> sorted = res;
  const double mad = 1.4826 * percentileOf(sorted, 0.5);
  std::vector<const Eigen::Vector3d*> keep;
  for (std::size_t k = 0; k < pts.size(); ++k)
    if (res[k] <= 3 * mad + 1e-9) keep.push_back(pts[k]);
  if (keep.size() >= 3) f = planeOf(principal(keep), keep.size());
  return f;
}

// The region's area with each pixel's mapped footprint checked against the region's own plane `pf`, where its
// depth lies on one (within three sigmas of the depth noise and half a millimetre of texture, seen at under 85
// degrees): a pixel whose mapped footprint departs from the plane's by more than a tenth, or that has none, takes
// the plane's. nullopt where the depth is not one plane or the map agrees everywhere. The map's chords are four
// depth pixels long, and near a concave corner they reach onto the other face; elsewhere the map stays (its
// per-pixel normals' noise averages out over the region, one plane's tilt error would not).
std::optional<double> planeCheckedArea(const cv::Mat& region, const cv::Rect& box, const geom::Camera& camera,
                                       std::span<const float> area, const PlaneFit& pf, const AreaOptions& o) {
  const double sigma = o.depthSigmaBaseMm + o.depthSigmaRel * pf.mean.z();
  const double facing = std::abs(pf.normal.dot(pf.mean.normalized()));
  if (!(pf.points >= 50 && pf.rms <= 3 * sigma + 0.5 && facing > std::cos(85.0 * M_PI / 180))) return std::nullopt;
  const auto fp = planeFootprint(box, camera, pf.normal, pf.normal.dot(pf.mean));
  if (!fp) return std::nullopt;
  double sum = 0;
  std::uint64_t replaced = 0;
  for (int y = box.y; y < box.y + box.height; ++y)
    for (int x = box.x; x < box.x + box.width; ++x) {
      if (!region.at<uchar>(y, x)) continue;
      const double plane = fp->at(box, x, y), map = area[std::size_t(y) * camera.width + x];
      const bool keep = std::isfinite(map) && std::abs(map - plane) <= kPlaneDeparture * plane;
      sum += keep ? map : plane;
      replaced += !keep;
    }
  if (replaced == 0) return std::nullopt;
  return sum;
}

// The region's pixels with a depth (every `step`-th in x and y, about 20 000 at most) back-projected, camera
// frame mm; `a` the region's pixel count and bounding box (image coordinates).
std::vector<Eigen::Vector3d> backProjected(const cv::Mat& region, const geom::Camera& camera, std::span<const float> depth,
                                           const iface::AreaResult& a) {
  std::vector<Eigen::Vector3d> pts;
  const int step = std::max(1, static_cast<int>(std::sqrt(double(a.count) / 20000.0)));
  for (int y = a.minY; y <= a.maxY; y += step)
    for (int x = a.minX; x <= a.maxX; x += step) {
      const std::size_t i = std::size_t(y) * camera.width + x;
      if (!region.at<uchar>(y, x) || !(depth[i] > 0)) continue;
      const auto r = camera.unproject({double(x), double(y)});
      if (r) pts.push_back(*r * depth[i]);
    }
  return pts;
}

// Extent on the surface: the 1st-99th percentile span of the points along their major and minor axes, widened by
// the two percent it leaves out; the mean depth and the pixel's size there.
void measureExtent(const std::vector<Eigen::Vector3d>& pts, const Principal& axes, const geom::Camera& camera,
                   AreaMeasurement& m) {
  const auto& [mean, es] = axes;
  const Eigen::Vector3d major = es.eigenvectors().col(2), minor = es.eigenvectors().col(1);
  std::vector<double> u, v;
  for (const auto& p : pts) u.push_back((p - mean).dot(major)), v.push_back((p - mean).dot(minor));
  m.length.value = (percentileOf(u, 0.99) - percentileOf(u, 0.01)) / 0.98;
  m.width.value = (percentileOf(v, 0.99) - percentileOf(v, 0.01)) / 0.98;
  m.meanDepthMm = mean.z();
  m.pixelSizeMm = mean.z() / std::sqrt(camera.fx * camera.fy);
}

// The 95 % uncertainties: the boundary (half a pixel all round, over `pixels` region pixels) and the scale (the
// depth noise at the mean depth, and 0.5 % of calibration).
void stateUncertainty(const cv::Mat& region, std::uint64_t pixels, const AreaOptions& o, AreaMeasurement& m) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(region.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  for (const auto& c : contours) m.perimeterPx += cv::arcLength(c, true);
  const double meanFoot = m.area.value / double(pixels);  // mm² per pixel, tilt included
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
  m.areaFootprintMap = m.area.value;
  m.areaScaleMap.value = b.validCount ? b.sum * double(b.count) / b.validCount : 0;

  const std::vector<Eigen::Vector3d> pts = backProjected(region, camera, depth, a);
  std::vector<const Eigen::Vector3d*> use;
  for (const auto& p : pts) use.push_back(&p);
  Principal axes;
  if (pts.size() >= 3) {
    axes = principal(use);
    measureExtent(pts, axes, camera, m);
  }
  // The footprint map checked against the region's own plane (planeCheckedArea).
  if (o.planeFootprint && pts.size() >= 50) {
    const PlaneFit pf = fitPlane(use, axes);
    m.planeRmsMm = pf.rms;
    if (const auto checked = planeCheckedArea(region, box, camera, area, pf, o)) m.area.value = *checked, m.footprintFromPlane = true;
  }
  stateUncertainty(region, a.count, o, m);
  return m;
}

}  // namespace dm::quantify
