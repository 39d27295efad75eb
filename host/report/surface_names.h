// Names for the inspection map's surfaces, by orientation and position, in the world frame of the run:
//   "wall, facing +y, x 0.00 to 7.00 m" (a vertical plane: the world axis its normal, turned toward the cameras,
//                                        is nearest to, and its span along the world axis nearest its level axis)
//   "floor, y -1.20 m, x 0.00 to 7.00 m" (a horizontal plane seen from above; "ceiling" seen from below; its
//                                        level along the world axis nearest to up)
// Plain ASCII: the PNG's font has no other characters.
#pragma once
#include <Eigen/Core>
#include <string>

#include "report/inspection_map.h"

namespace dm::report {

// `up`: the world's up direction; `viewpoint`: where the cameras were (their mean centre).
std::string surfaceName(const MapPlane& plane, const Eigen::Vector3d& up, const Eigen::Vector3d& viewpoint);

}  // namespace dm::report
