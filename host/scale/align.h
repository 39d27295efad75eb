// Scale maps for one camera rig (paper 000 §2.3): each frame's depth image aligned to the RGB image
// (depth_warp) and turned into per-pixel scale and footprint-area maps (scale_map), on the run's backend (the
// device or the reference kernels). Ray maps are computed once per rig.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/backend.h"
#include "geom/camera.h"
#include "geom/pose.h"
#include "iface/depth_warp.h"
#include "iface/scale_map.h"

namespace dm::scale {

// Undistorted normalized ray (x, y) of every pixel centre; NaN where undistortion does not converge.
std::vector<iface::vec2> rayMap(const geom::Camera& cam);
iface::DepthProjectParams projectParams(const geom::Camera& depth, const geom::Camera& out,
                                        const geom::Pose& depthToRgb, double depthScaleMm);

// The footprint-area difference baseline in output pixels: four depth pixels (`depthPx` output pixels each),
// in whole depth pixels, so always a multiple of 4 (scale_map then reads its neighbours as whole quads).
std::uint32_t areaStep(double depthPx);

struct AlignOptions {
  double outScale = 1.0;       // output resolution relative to the RGB image: 1, 1/2, 1/4, ...
  float edgeAbsMm = 10;        // depth discontinuity: spread > edgeAbsMm + edgeRel * depth (noise margin)
  float edgeRel = 0;           // 0: sqrt(2) tan(80 deg) / depth fx, so a surface seen at up to 80 degrees
                               // incidence (a ToF sensor's limit) stays connected across a diagonal depth pixel
  std::uint32_t areaStep = 0;  // footprint-area difference baseline (px); 0: four depth pixels (noise)
};

struct AlignedFrame {
  int width = 0, height = 0;        // output size
  std::vector<float> depth;         // mm in the RGB camera frame, 0 = invalid
  std::vector<float> sx, sy, area;  // mm/px, mm/px, mm²; NaN = invalid
};

// sx = d / fx and sy = d / fy where the depth is valid and the pixel has a ray (NaN elsewhere): exactly what
// scale_map writes (one float division), so the maps need not be stored or moved.
AlignedFrame withScales(int width, int height, DepthAndArea maps, float fx, float fy,
                        std::span<const iface::vec2> rays);

class Aligner {
 public:
  Aligner(Backend& backend, const geom::Camera& depth, const geom::Camera& rgb, const geom::Pose& depthToRgb,
          double depthScaleMm, const AlignOptions& options = {});
  Aligner(const Aligner&) = delete;
  Aligner& operator=(const Aligner&) = delete;

  // Aligned depth and the footprint area only (what a frame product keeps).
  DepthAndArea alignMaps(std::span<const std::uint16_t> depth);
  // All four maps.
  AlignedFrame align(std::span<const std::uint16_t> depth);
  AlignedFrame withScales(DepthAndArea maps) const;
  const geom::Camera& outputCamera() const { return out_; }
  std::span<const iface::vec2> outputRays() const { return outRays_; }  // the RGB camera's per-pixel rays
  const AlignParams& params() const { return params_; }

 private:
  geom::Camera depthCam_, out_;
  AlignParams params_;
  std::vector<iface::vec2> depthRays_, outRays_;
  std::unique_ptr<AlignKernel> kernel_;
};

}  // namespace dm::scale
