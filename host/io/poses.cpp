#include "poses.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <charconv>
#include <cmath>
#include <sstream>

#include "format_error.h"

namespace dm::io {

namespace {

std::vector<double> lineNumbers(const std::string& line, const std::string& source, std::size_t n) {
  std::vector<double> v;
  std::istringstream s(line);
  std::string t;
  while (s >> t) {
    double x = 0;
    auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
    if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(x))
      throw formatError(source, "line " + std::to_string(n), "expected a number, got '" + t + "'");
    v.push_back(x);
  }
  return v;
}

bool skip(const std::string& line) {
  const auto p = line.find_first_not_of(" \t\r");
  return p == std::string::npos || line[p] == '#';
}

geom::Pose camToWorldQuat(const double* t, const double* q, const std::string& source, std::size_t n) {
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::abs(norm - 1) < 1e-2))
    throw formatError(source, "line " + std::to_string(n), "quaternion is not unit length (norm " + std::to_string(norm) + ")");
  const Eigen::Quaterniond qq(q[3] / norm, q[0] / norm, q[1] / norm, q[2] / norm);  // file: qx qy qz qw
  const geom::Pose cw{qq.toRotationMatrix(), Eigen::Vector3d(t[0], t[1], t[2]) * 1000.0};
  return cw.inverse();
}

geom::Pose fromMatrix(const Eigen::Matrix4d& m, const std::string& source, const std::string& where) {
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if (!((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-3) || !(R.determinant() > 0) ||
      !(m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).isZero(1e-9))
    throw formatError(source, where, "not a rigid 4x4 transform");
  // Files round their matrices: use the nearest rotation so the inverse keeps the camera centre exact.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const geom::Pose cw{svd.matrixU() * svd.matrixV().transpose(), m.topRightCorner<3, 1>() * 1000.0};
  return cw.inverse();
}

}  // namespace

std::vector<StampedPose> readTumTrajectory(std::istream& in, const std::string& source) {
  std::vector<StampedPose> out;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (skip(line)) continue;
    const auto v = lineNumbers(line, source, n);
    if (v.size() != 8)
      throw formatError(source, "line " + std::to_string(n), "expected 8 values (timestamp tx ty tz qx qy qz qw), got " + std::to_string(v.size()));
    out.push_back({v[0], camToWorldQuat(&v[1], &v[4], source, n)});
  }
  if (out.empty()) throw formatError(source, "", "no poses");
  return out;
}

std::vector<geom::Pose> readTxyzQxyzw(std::istream& in, const std::string& source) {
  std::vector<geom::Pose> out;
  std::string line;
  for (std::size_t n = 1; std::getline(in, line); ++n) {
    if (skip(line)) continue;
    const auto v = lineNumbers(line, source, n);
    if (v.size() != 7)
      throw formatError(source, "line " + std::to_string(n), "expected 7 values (tx ty tz qx qy qz qw), got " + std::to_string(v.size()));
    out.push_back(camToWorldQuat(&v[0], &v[3], source, n));
  }
  if (out.empty()) throw formatError(source, "", "no poses");
  return out;
}

geom::Pose readMatrix4CamToWorld(std::istream& in, const std::string& source) {
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<double> v;
  std::istringstream lines(all);
  std::string line;
  for (std::size_t n = 1; std::getline(lines, line); ++n) {
    if (skip(line)) continue;
    for (double x : lineNumbers(line, source, n)) v.push_back(x);
  }
  if (v.size() != 16) throw formatError(source, "", "expected a 4x4 matrix (16 numbers), got " + std::to_string(v.size()));
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) m(i / 4, i % 4) = v[i];
  return fromMatrix(m, source, "");
}

std::vector<geom::Pose> readRedwoodLog(std::istream& in, const std::string& source) {
  std::vector<geom::Pose> out;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (skip(line)) continue;
    const auto head = lineNumbers(line, source, n);
    if (head.size() != 3) throw formatError(source, "line " + std::to_string(n), "expected a 3-number frame header");
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      if (!std::getline(in, line)) throw formatError(source, "line " + std::to_string(n + 1), "truncated 4x4 matrix");
      ++n;
      const auto row = lineNumbers(line, source, n);
      if (row.size() != 4) throw formatError(source, "line " + std::to_string(n), "expected 4 numbers per matrix row");
      for (int c = 0; c < 4; ++c) m(r, c) = row[c];
    }
    out.push_back(fromMatrix(m, source, "frame ending at line " + std::to_string(n)));
  }
  if (out.empty()) throw formatError(source, "", "no poses");
  return out;
}

}  // namespace dm::io
