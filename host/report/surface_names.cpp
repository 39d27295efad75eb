#include "surface_names.h"

#include <cmath>
#include <cstdio>

namespace dm::report {

namespace {

// The world axis nearest to `d`, with its sign: "+x", "-z", ...
std::string axisName(const Eigen::Vector3d& d, int* index = nullptr) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(d[i]) > std::abs(d[k])) k = i;
  if (index) *index = k;
  return std::string(d[k] < 0 ? "-" : "+") + "xyz"[k];
}

std::string metres(double mm) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", mm / 1000 + 0.0);  // + 0.0: no "-0.00"
  std::string s = b;
  if (s == "-0.00") s = "0.00";
  return s;
}

// The span of the plane along the world axis nearest its level axis u: "x 0.00 to 7.00 m".
std::string span(const MapPlane& p) {
  int k = 0;
  axisName(p.u, &k);
  double a = (p.origin + p.u0 * p.u)[k], b = (p.origin + p.u1 * p.u)[k];
  if (a > b) std::swap(a, b);
  return std::string(1, "xyz"[k]) + " " + metres(a) + " to " + metres(b) + " m";
}

}  // namespace

std::string surfaceName(const MapPlane& p, const Eigen::Vector3d& upIn, const Eigen::Vector3d& viewpoint) {
  const Eigen::Vector3d up = upIn.norm() > 0 ? upIn.normalized() : Eigen::Vector3d(0, -1, 0);
  Eigen::Vector3d n = p.normal.normalized();
  const bool seen = viewpoint.allFinite();
  if (seen && n.dot(viewpoint - p.origin) < 0) n = -n;  // the side the cameras saw
  if (std::abs(n.dot(up)) > 0.8) {
    int k = 0;
    axisName(up, &k);
    const std::string kind = !seen ? "horizontal surface" : n.dot(up) > 0 ? "floor" : "ceiling";
    return kind + ", " + std::string(1, "xyz"[k]) + " " + metres(p.origin[k]) + " m, " + span(p);
  }
  return "wall, facing " + (seen ? axisName(n) : "+/-" + axisName(n).substr(1)) + ", " + span(p);
}

}  // namespace dm::report
