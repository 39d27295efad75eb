// The Femto Bolt-like rig the quantification tests render single views with (RGB at a chosen size, 512x512
// depth, 4x4 supersampling near edges), and a pose facing a point of a surface from a distance, tilted about
// the image's vertical.
#pragma once
#include <Eigen/Geometry>

#include "synth/render.h"
#include "synth/synth.h"

namespace dm::test {

struct ViewRig {
  synth::Sensor sensor;
  synth::RayTable rgbRays, depthRays;
};

inline ViewRig viewRig(int width, int height) {
  synth::SynthOptions so;
  so.preset = "ci";
  so.rgbWidth = width;
  so.rgbHeight = height;
  so.depthWidth = 512;
  so.depthHeight = 512;
  so.rgbSamples = 4;
  ViewRig r{synth::makeSensor(synth::withPresetDefaults(so)), {}, {}};
  r.rgbRays = synth::makeRayTable(r.sensor.rgb, 1);
  r.depthRays = synth::makeRayTable(r.sensor.depth, 2);
  return r;
}

// World->camera pose `distance` mm from `centre` on surface `s`, its view axis turned `tiltDeg` from the
// surface normal about the image's vertical (the world's up, or the surface's v for a floor-like surface).
inline geom::Pose facing(const synth::Surface& s, const Eigen::Vector3d& centre, double tiltDeg, double distance) {
  const Eigen::Vector3d up = std::abs(s.normal().y()) > 0.9 ? Eigen::Vector3d(s.v) : Eigen::Vector3d(0, 1, 0);
  const Eigen::Vector3d dir = Eigen::AngleAxisd(tiltDeg * M_PI / 180, up) * s.normal();
  return geom::lookAt(centre + dir * distance, -dir, up);
}

}  // namespace dm::test
