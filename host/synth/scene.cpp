#include "scene.h"

#include <stdexcept>

namespace dm::synth {

using Eigen::Vector3d;

bool Surface::contains(double s, double t) const {
  if (s < 0 || t < 0 || s > width || t > height) return false;
  for (const Opening& o : openings)
    if (s > o.s0 && s < o.s1 && t > o.t0 && t < o.t1) return false;
  return true;
}

double Scene::faceZ(double x) const {
  for (const Step& st : profile)
    if (x >= st.x0 && x <= st.x1) return st.z;
  return 0;
}

std::optional<Hit> Scene::intersect(const Vector3d& origin, const Vector3d& dir, double minDistance) const {
  std::optional<Hit> best;
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    const Surface& f = surfaces[i];
    const Vector3d n = f.normal();
    const double denom = dir.dot(n);
    if (denom >= -1e-12) continue;  // parallel or seen from behind
    const double d = (f.origin - origin).dot(n) / denom;
    if (d <= minDistance || (best && d >= best->distance)) continue;
    const Vector3d rel = origin + d * dir - f.origin;
    const double s = rel.dot(f.u), t = rel.dot(f.v);
    if (!f.contains(s, t)) continue;
    best = Hit{d, static_cast<int>(i), s, t};
  }
  return best;
}

namespace {

Surface rect(int id, std::string name, Vector3d origin, Vector3d u, Vector3d v, double w, double h) {
  Surface s;
  s.id = id;
  s.name = std::move(name);
  s.origin = origin;
  s.u = u.normalized();
  s.v = v.normalized();
  s.width = w;
  s.height = h;
  return s;
}

// An abutment: wall (Z = 0, facing +Z) standing on a footing that steps out `footDepth` towards the
// cameras, and a pilaster standing `pilDepth` proud of the wall. Surfaces facing the cameras only.
Scene abutment(const std::string& preset, double length, double height, double footHeight, double footDepth,
               double pilX, double pilWidth, double pilDepth) {
  const Vector3d X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  Scene sc;
  sc.preset = preset;
  const double wallH = height - footHeight;
  // Wall left and right of the pilaster (one surface each, so no surface is hidden behind another).
  sc.surfaces.push_back(rect(0, "wall-left", Vector3d(0, footHeight, 0), X, Y, pilX, wallH));
  sc.surfaces.push_back(
      rect(1, "wall-right", Vector3d(pilX + pilWidth, footHeight, 0), X, Y, length - pilX - pilWidth, wallH));
  sc.surfaces.push_back(rect(2, "pilaster-front", Vector3d(pilX, footHeight, pilDepth), X, Y, pilWidth, wallH));
  // Pilaster sides: the left side faces -X, the right side faces +X.
  sc.surfaces.push_back(rect(3, "pilaster-left", Vector3d(pilX, footHeight, 0), Z, Y, pilDepth, wallH));
  sc.surfaces.back().u = Z;
  sc.surfaces.back().v = Y;  // Z x Y = -X
  sc.surfaces.push_back(
      rect(4, "pilaster-right", Vector3d(pilX + pilWidth, footHeight, pilDepth), -Z, Y, pilDepth, wallH));
  // Footing: top (facing +Y) and front (facing +Z).
  sc.surfaces.push_back(rect(5, "footing-top", Vector3d(0, footHeight, footDepth), X, -Z, length, footDepth));
  sc.surfaces.push_back(rect(6, "footing-front", Vector3d(0, 0, footDepth), X, Y, length, footHeight));
  sc.length = length;
  sc.profile = {{pilX, pilX + pilWidth, pilDepth}};
  return sc;
}

}  // namespace

Scene makeScene(const std::string& preset) {
  if (preset == "abutment") {
    Scene sc = abutment(preset, 7000, 3000, 500, 400, 3200, 600, 300);
    // A camera 0.9 m above ground with up, level and down tilts sees the wall from about 0.6 to 1.5 m and
    // the back of the footing top at 35-45 degrees; the footing front is below its field of view.
    sc.cameraHeight = 900;
    sc.inspected = {{0, 150, 100, 3050, 950}, {1, 150, 100, 3050, 950}, {2, 60, 100, 540, 950},
                    {3, 40, 100, 260, 950},   {4, 40, 100, 260, 950},   {5, 200, 220, 6800, 380}};
    return sc;
  }
  if (preset == "ci") {
    Scene sc = abutment(preset, 2400, 1800, 300, 250, 1100, 300, 200);
    sc.cameraHeight = 700;
    sc.inspected = {
        {0, 100, 100, 1000, 700}, {1, 100, 100, 900, 700}, {2, 30, 100, 270, 700}, {5, 200, 160, 2200, 240}};
    return sc;
  }
  if (preset == "diaphragm") {
    // Box-girder cell interior, looking towards the diaphragm (end wall at Z = 0, facing +Z); side walls at
    // X = 0 (facing +X) and X = W (facing -X); ceiling at Y = H (facing -Y); the floor is not inspected.
    const double W = 2200, H = 2000, L = 5000;
    const Vector3d X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
    Scene sc;
    sc.preset = preset;
    sc.length = L;
    sc.cameraHeight = 1000;
    sc.surfaces.push_back(rect(0, "diaphragm", Vector3d(0, 0, 0), X, Y, W, H));
    sc.surfaces.back().openings.push_back({800, 700, 1400, 1300});                // duct / access opening
    sc.surfaces.push_back(rect(1, "side-left", Vector3d(0, 0, L), -Z, Y, L, H));  // (-Z) x Y = +X
    sc.surfaces.push_back(rect(2, "side-right", Vector3d(W, 0, 0), Z, Y, L, H));  // Z x Y = -X
    sc.surfaces.push_back(rect(3, "ceiling", Vector3d(0, H, 0), X, Z, W, L));     // X x Z = -Y
    sc.surfaces.push_back(rect(4, "floor", Vector3d(0, 0, L), X, -Z, W, L));      // X x -Z = +Y
    sc.inspected = {
        {0, 150, 300, 2050, 1800}, {1, 400, 300, 4200, 1800}, {2, 800, 300, 4600, 1800}, {3, 300, 800, 1900, 4200}};
    return sc;
  }
  throw std::invalid_argument("unknown preset '" + preset + "' (expected abutment, diaphragm or ci)");
}

}  // namespace dm::synth
