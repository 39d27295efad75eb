#include "sensor.h"

#include <Eigen/Geometry>

namespace dm::synth {

Sensor femtoBoltLike(int rgbWidth, int rgbHeight, int depthWidth, int depthHeight) {
  Sensor s;
  s.rgb = geom::Camera::fromFov(rgbWidth, rgbHeight, 80, 51);
  s.rgb.cx += 0.0021 * rgbWidth;  // a principal point a little off centre, as calibrations report
  s.rgb.cy -= 0.0017 * rgbHeight;
  s.rgb.dist = {0.075, -0.065, 0.0006, -0.0004, 0.018, 0, 0, 0};
  s.depth = geom::Camera::fromFov(depthWidth, depthHeight, 120, 120);
  s.depth.dist = {0.02, -0.004, 0, 0, 0, 0, 0, 0};
  // Depth camera 32 mm to the side (-x of RGB), 1.5 mm down, 1 mm back; tilted 6 degrees about x and 0.4 about y.
  s.depthToRgb.R = (Eigen::AngleAxisd(6.0 * M_PI / 180, Eigen::Vector3d::UnitX()) *
                    Eigen::AngleAxisd(0.4 * M_PI / 180, Eigen::Vector3d::UnitY()))
                       .toRotationMatrix();
  s.depthToRgb.t = Eigen::Vector3d(-32.0, 1.5, 1.0);
  return s;
}

}  // namespace dm::synth
