// The synthetic structure: planar rectangular surfaces (with optional rectangular openings) in a world frame
// in millimetres: X along the structure, Y up, Z out of the main wall towards the cameras.
// A surface point has surface coordinates (s, t) in mm: p = origin + s * u + t * v, 0 <= s <= width,
// 0 <= t <= height; the normal u x v faces the free side (where cameras are).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace dm::synth {

struct Opening {  // a rectangular hole in surface coordinates (e.g. a duct through a diaphragm)
  double s0, t0, s1, t1;
};

struct Surface {
  int id = 0;
  std::string name;
  Eigen::Vector3d origin, u, v;  // u, v orthonormal
  double width = 0, height = 0;  // extent along u and v (mm)
  std::vector<Opening> openings;

  Eigen::Vector3d normal() const { return u.cross(v); }
  Eigen::Vector3d point(double s, double t) const { return origin + s * u + t * v; }
  bool contains(double s, double t) const;  // inside the extent and not in an opening
};

struct Hit {
  double distance = 0;  // along the ray (mm, ray direction unit length)
  int surface = -1;     // index into Scene::surfaces
  double s = 0, t = 0;  // surface coordinates of the hit
};

struct Scene {
  std::string preset;
  std::vector<Surface> surfaces;
  // The band of the structure the trajectories inspect, for defect placement: per surface, the part of its
  // (s, t) rectangle that cameras see well.
  struct Band {
    int surface;
    double s0, t0, s1, t1;
  };
  std::vector<Band> inspected;
  // For the abutment-like presets: the robot's camera height (mm) and, along X, the Z of the face in front
  // (wall or pilaster), so a trajectory keeps its standoff to whatever it faces.
  double cameraHeight = 900;
  double length = 0;  // along X
  struct Step {
    double x0, x1, z;
  };
  std::vector<Step> profile;
  double faceZ(double x) const;

  // Nearest front-facing surface hit by the ray origin + d * dir (dir unit), d > minDistance.
  std::optional<Hit> intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                               double minDistance = 1e-6) const;
};

// Presets: "abutment" (wall, footing step, pilaster), "diaphragm" (box-girder interior with a duct opening),
// "ci" (a small abutment).
Scene makeScene(const std::string& preset);

}  // namespace dm::synth
