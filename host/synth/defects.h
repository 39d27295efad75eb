// Ground-truth defects on the synthetic surfaces, in surface coordinates (mm). Cracks are polylines with a
// width per vertex (linear between vertices); the crack occupies the points within width/2 of the polyline.
// Area defects are simple polygons. Each defect has exact measurements computed from its geometry.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/classes.h"

#include "scene.h"

namespace dm::synth {

struct Defect {
  int id = 0;
  int cls = 0;                          // 0 crack ... 8 efflorescence
  int surface = 0;                      // index into Scene::surfaces
  std::string shape;                    // crack: "meander", "x", "t", "branch"; area: "blob", "streak"
  int group = -1;                       // defects generated together (the two cracks of an X or a T); -1 alone
  std::vector<Eigen::Vector2d> points;  // crack polyline, or polygon vertices (counter-clockwise)
  std::vector<double> widths;           // crack: width (mm) at each vertex
  std::vector<double> reflectance;      // crack: interior / surface radiance at each vertex (photometry.h)
  Eigen::Vector2d lo, hi;               // bounding box in surface coordinates (crack: including width)

  // Exact measurements.
  double length = 0;     // crack: along the polyline (actual length, mm)
  double endToEnd = 0;   // crack: distance between the ends (mm)
  double meanWidth = 0;  // crack: length-weighted mean width (mm)
  double maxWidth = 0;   // crack: max width (mm)
  double area = 0;       // mm²: polygon area, or crack ∫ width ds

  bool isCrack() const { return isLineClass(cls); }
  // Crack: distance from q to the polyline minus the local half width (< 0 inside). Area: signed distance
  // approximation (< 0 inside). Used for rendering coverage.
  bool contains(const Eigen::Vector2d& q) const;
  // Distance (mm) from q to where the defect's edge is: crack, to the centreline minus the local half
  // width; polygon, to the nearest edge. Used to supersample only pixels near an edge.
  double edgeDistance(const Eigen::Vector2d& q) const;
  // Crack: the interior reflectance at the polyline point nearest q (linear between vertices).
  double reflectanceAt(const Eigen::Vector2d& q) const;
};

// Per surface, a uniform grid of the defects near each cell: polygons by their bounding box, cracks only
// along their segments (each grown by `margin` and the half width).
class DefectIndex {
 public:
  DefectIndex(const Scene& scene, const std::vector<Defect>& defects, double cell, double margin);
  // Defects whose grown box may contain (s, t) on surface `surface`; empty when none.
  const std::vector<int>& near(int surface, double s, double t) const;

 private:
  struct Grid {
    double cell = 1;
    int nx = 0, ny = 0;
    std::vector<std::vector<int>> cells;
  };
  std::vector<Grid> grids_;
  std::vector<int> empty_;
};

struct DefectPlan {
  int meanders = 0, crossings = 0, tees = 0, branches = 0;  // crack groups
  int areaPerClass = 1;                                     // of each of the 8 area classes
};
DefectPlan defaultPlan(const std::string& preset);

// Places the plan's defects in the scene's inspected bands, without overlaps. Deterministic per rng state.
std::vector<Defect> generateDefects(const Scene& scene, const DefectPlan& plan, std::mt19937_64& rng);

// Fills the measurement fields and the bounding box from points and widths.
void measure(Defect& d);

}  // namespace dm::synth
