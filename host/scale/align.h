// The scale-map stage for one camera rig (paper 000 §2.3): each frame's depth image aligned to the RGB
// image (depth_warp) and turned into per-pixel scale and footprint-area maps (scale_map), on the GPU or on
// the reference kernels (ctx == nullptr: no Vulkan at all). Ray maps are computed once per rig.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"
#include "iface/depth_warp.h"
#include "iface/scale_map.h"

namespace dm::engine {
class Context;
class Buffer;
class DepthWarp;
class ScaleMap;
}  // namespace dm::engine

namespace dm::scale {

// Undistorted normalized ray (x, y) of every pixel centre; NaN where undistortion does not converge.
std::vector<iface::vec2> rayMap(const geom::Camera& cam);
iface::DepthProjectParams projectParams(const geom::Camera& depth, const geom::Camera& out,
                                        const geom::Pose& depthToRgb, double depthScaleMm);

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

class Aligner {
 public:
  Aligner(engine::Context* ctx, const geom::Camera& depth, const geom::Camera& rgb, const geom::Pose& depthToRgb,
          double depthScaleMm, const AlignOptions& options = {});
  ~Aligner();
  Aligner(const Aligner&) = delete;
  Aligner& operator=(const Aligner&) = delete;

  AlignedFrame align(std::span<const std::uint16_t> depth);
  const geom::Camera& outputCamera() const { return out_; }
  bool onGpu() const { return ctx_ != nullptr; }

 private:
  engine::Context* ctx_;
  geom::Camera depthCam_, out_;
  AlignOptions options_;
  iface::DepthProjectParams project_;
  iface::ScaleMapParams scale_;
  std::vector<iface::vec2> depthRays_, outRays_;
  std::unique_ptr<engine::Buffer> depthRaysGpu_, outRaysGpu_;
  std::unique_ptr<engine::DepthWarp> warp_;
  std::unique_ptr<engine::ScaleMap> map_;
};

}  // namespace dm::scale
