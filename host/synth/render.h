// Ray-cast rendering of a synthetic frame: the RGB image (supersampled where defects or depth edges are, so a
// crack thinner than a pixel darkens it by its coverage), the per-pixel ground truth (defect instance with
// the largest coverage, camera-frame depth and surface at the pixel centre), and the ToF-like depth image.
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "defects.h"
#include "geom/pose.h"
#include "scene.h"
#include "sensor.h"
#include "texture.h"

namespace dm::synth {

struct World {
  Scene scene;
  std::vector<Defect> defects;
  Photometry photometry;  // the camera's response and the surfaces' look (photometry.h)
  DefectIndex index;
  Texture texture;
  // Cracks without interior reflectances get them drawn from the photometry's range (deterministic per seed).
  World(Scene s, std::vector<Defect> d, std::uint64_t seed, const Photometry& photometry);
  World(Scene s, std::vector<Defect> d, std::uint64_t seed) : World(std::move(s), std::move(d), seed, drawPhotometry({}, seed)) {}
};

// Undistorted normalized ray (x, y) per sample position of a camera; `perPixel` samples per pixel on a
// regular sub-grid (1 = pixel centres, 4 = 2x2, ...).
struct RayTable {
  int width = 0, height = 0, perPixel = 1;
  std::vector<float> x, y;  // invalid rays: NaN
};
RayTable makeRayTable(const geom::Camera& cam, int perPixelSide);

struct RgbFrame {
  cv::Mat bgr;       // CV_8UC3
  cv::Mat instance;  // CV_16U: defect id + 1 covering most of the pixel (0 none); an area defect only where it
                     // covers more than half the pixel, a crack wherever it crosses it
  cv::Mat zbuf;      // CV_32F: camera-frame z (mm) at the pixel centre, 0 where nothing is hit
  cv::Mat surface;   // CV_8U: surface index at the pixel centre, 255 none
  cv::Mat linear;    // CV_32FC3 (RGB order): linear radiance at the pixels before the optics' blur, the transfer
                     // curve and noise, when asked for
};

// `exposure` scales the light; `seed` makes the sensor noise (deterministic, per pixel). The world's photometry
// gives the vignetting, the optics' blur (a Gaussian on the linear radiance), the transfer curve and the noise.
RgbFrame renderRgb(const World& world, const Sensor& sensor, const RayTable& rays, const geom::Pose& worldToRgb,
                   double exposure, std::uint64_t seed, bool keepLinear = false);

// Depth image (CV_16U, mm, 0 = invalid) from the depth camera of a rig whose RGB camera has pose worldToRgb.
// `rays` must be makeRayTable(sensor.depth, 2).
cv::Mat renderDepth(const World& world, const Sensor& sensor, const RayTable& rays, const geom::Pose& worldToRgb,
                    std::uint64_t seed);

// Exact camera-frame depth (mm) at a pixel centre, by ray casting (0 when nothing is hit). For tests.
double trueDepthAt(const World& world, const geom::Camera& cam, const geom::Pose& worldToCam, double u, double v);

}  // namespace dm::synth
