#include "ifc_geometry.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "cluster/plane_raster.h"

namespace dm::report {

double FaceSet::area() const {
  double a = 0;
  for (const auto& t : triangles)
    a += 0.5 * (vertices[t[1]] - vertices[t[0]]).cross(vertices[t[2]] - vertices[t[0]]).norm();
  return a;
}

FaceSet areaBody(const std::vector<Eigen::Vector3f>& points, const quantify::DefectRecord& d, double cellMm) {
  FaceSet f;
  if (points.size() < 3) return f;
  const Eigen::Vector3d u = d.axes.col(0), v = d.axes.col(1);
  const auto r = cluster::planeRaster(points, nullptr, d.centroid, u, v, cellMm);
  const cv::Mat cells = r.covered();
  // Each row's runs of covered cells as quads: the outline stays concave where the defect is, holes stay open.
  auto corner = [&](double cu, double cv) { return d.centroid + (r.u0 + cu * r.cell) * u + (r.v0 + cv * r.cell) * v; };
  for (int y = 0; y < cells.rows; ++y) {
    const uchar* row = cells.ptr<uchar>(y);
    for (int x = 0; x < cells.cols;) {
      if (!row[x]) {
        ++x;
        continue;
      }
      const int x0 = x;
      while (x < cells.cols && row[x]) ++x;
      const int base = static_cast<int>(f.vertices.size());
      f.vertices.push_back(corner(x0, y));
      f.vertices.push_back(corner(x, y));
      f.vertices.push_back(corner(x, y + 1));
      f.vertices.push_back(corner(x0, y + 1));
      f.triangles.push_back({base, base + 1, base + 2});
      f.triangles.push_back({base, base + 2, base + 3});
    }
  }
  return f;
}

FaceSet crackBody(const std::vector<Eigen::Vector3f>& points, const quantify::DefectRecord& d, double widthMm,
                  double binMm) {
  FaceSet f;
  if (points.size() < 2 || !(widthMm > 0)) return f;
  const Eigen::Vector3d along = d.axes.col(0), normal = d.axes.col(2);
  // Bins along the main axis: the mean of each bin's points is a polyline vertex.
  std::map<long, std::pair<Eigen::Vector3d, int>> bins;
  for (const auto& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    auto& [sum, n] = bins[std::lround(std::floor((q - d.centroid).dot(along) / binMm))];
    if (n == 0) sum.setZero();
    sum += q;
    ++n;
  }
  std::vector<Eigen::Vector3d> line;
  for (const auto& [k, b] : bins) line.push_back(b.first / b.second);
  if (line.size() < 2) {  // shorter than a bin: the points' extent along the axis
    double lo = 0, hi = 0;
    for (const auto& p : points) {
      const double t = (p.cast<double>() - d.centroid).dot(along);
      lo = std::min(lo, t), hi = std::max(hi, t);
    }
    line = {d.centroid + lo * along, d.centroid + hi * along};
  }
  const int n = static_cast<int>(line.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d tangent = (line[std::min(i + 1, n - 1)] - line[std::max(i - 1, 0)]).normalized();
    Eigen::Vector3d side = normal.cross(tangent);
    if (side.norm() < 1e-9) side = d.axes.col(1);
    side = side.normalized() * (widthMm / 2);
    f.vertices.push_back(line[i] - side);
    f.vertices.push_back(line[i] + side);
  }
  for (int i = 0; i + 1 < n; ++i) {
    f.triangles.push_back({2 * i, 2 * i + 1, 2 * i + 3});
    f.triangles.push_back({2 * i, 2 * i + 3, 2 * i + 2});
  }
  return f;
}

FaceSet hostBody(const PlaneSegmentation& planes) {
  FaceSet f;
  for (const auto& p : planes.planes) {
    const int base = static_cast<int>(f.vertices.size());
    for (const auto& [a, b] : {std::pair{p.u0, p.v0}, std::pair{p.u1, p.v0}, std::pair{p.u1, p.v1}, std::pair{p.u0, p.v1}})
      f.vertices.push_back(p.origin + a * p.u + b * p.v);
    f.triangles.push_back({base, base + 1, base + 2});
    f.triangles.push_back({base, base + 2, base + 3});
  }
  return f;
}

}  // namespace dm::report
