#include "min_size.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/classes.h"
#include "plane_raster.h"

namespace dm::cluster {

void MinSize::check() const {
  if (!(crackLengthMm >= 0) || !std::isfinite(crackLengthMm)) throw std::invalid_argument("cluster.min_crack_length_mm must be >= 0");
  if (!(areaMm2 >= 0) || !std::isfinite(areaMm2)) throw std::invalid_argument("cluster.min_area_mm2 must be >= 0");
}

double coveredAreaMm2(const std::vector<Eigen::Vector3f>& points, const Instance& inst, double voxelMm) {
  if (!(voxelMm > 0) || inst.points.empty()) return 0;
  return planeRaster(points, &inst.points, inst.centroid, inst.axes.col(0), inst.axes.col(1), voxelMm).area();
}

int dropBelowMinSize(ClusterResult& r, const std::vector<Eigen::Vector3f>& points, double voxelMm, const MinSize& m) {
  std::vector<Instance> kept;
  std::vector<int> newId(r.instances.size(), -1);
  for (auto& inst : r.instances) {
    const bool small = isLineClass(inst.cls) ? inst.extent.x() < m.crackLengthMm
                                             : coveredAreaMm2(points, inst, voxelMm) < m.areaMm2;
    if (small) continue;
    newId[inst.id] = static_cast<int>(kept.size());
    inst.id = newId[inst.id];
    kept.push_back(std::move(inst));
  }
  const int dropped = static_cast<int>(r.instances.size() - kept.size());
  r.instances = std::move(kept);
  for (int& id : r.instanceOf)
    if (id >= 0) id = newId[id];
  return dropped;
}

}  // namespace dm::cluster
