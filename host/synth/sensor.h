// The simulated RGB-D sensor: both cameras, the depth->RGB extrinsic and the depth noise model.
// Default: Orbbec Femto Bolt-like (RGB 3840x2160, 80x51 degrees, mild radial distortion; depth 512x512 wide
// field of view 120x120 degrees; depth camera about 32 mm beside the RGB camera, tilted 6 degrees).
#pragma once
#include "geom/camera.h"
#include "geom/pose.h"

namespace dm::synth {

struct DepthNoise {
  double baseMm = 0.5;  // sigma(z) = baseMm + relative * z: 1.0 mm at 0.5 m, 1.5 mm at 1 m
  double relative = 0.001;
  double minRangeMm = 250;  // closer or farther: invalid (0)
  double maxRangeMm = 2880;
  double maxIncidenceDeg = 80;  // grazing beyond this: invalid
  double dropout = 0.003;       // random invalid pixels
  double edgeJumpMm = 30;       // samples of one pixel spread more than this: a mixed pixel
  double edgeMixed = 0.5;       // mixed pixels: this fraction report the mean of what they saw, the rest 0
};

struct Sensor {
  geom::Camera rgb, depth;
  geom::Pose depthToRgb;  // p_rgb = R * p_depth + t (mm)
  DepthNoise noise;
  int rgbSamples = 8;  // supersampling near defects and depth edges: rgbSamples^2 rays per pixel
};

Sensor femtoBoltLike(int rgbWidth = 3840, int rgbHeight = 2160, int depthWidth = 512, int depthHeight = 512);

}  // namespace dm::synth
