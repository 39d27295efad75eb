// GPU wrapper of depth_warp (contract: shaders/iface/depth_warp.h; twin: kernels-ref/depth_warp.h).
// One frame per run(): upload the depth image, then project, reset, raster (one pass with 64-bit atomics
// where the device has them and the z-buffer fits one binding, else two), resolve in one submission. Results stay on
// the device until the next run (alignedDepth() feeds scale_map directly).
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "engine/buffer.h"
#include "engine/pipeline.h"
#include "engine/recorder.h"
#include "iface/depth_warp.h"

namespace dm::engine {

class Context;

class DepthWarp {
 public:
  explicit DepthWarp(Context& ctx);

  // `rays`: vec2 per depth pixel (the depth camera's undistortion map, uploaded once per camera).
  void run(std::span<const std::uint16_t> depth, const Buffer& rays, const iface::DepthProjectParams& project,
           float edgeAbsMm, float edgeRel);
  // Raster and resolve only, on vertices already on the device (tests hold these exact against the twin).
  void rasterize(const Buffer& vertices, std::uint32_t depthWidth, std::uint32_t depthHeight, std::uint32_t outWidth,
                 std::uint32_t outHeight, float edgeAbsMm, float edgeRel);

  const Buffer& vertices() const { return verts_; }
  // The winning triangle per output pixel of the last run (DW_NONE where none), read back from the device.
  std::vector<std::uint32_t> downloadWinners() const;
  bool lastOnePass() const { return lastWide_; }            // the last raster was raster64's one pass
  const Buffer& alignedDepth() const { return depthOut_; }  // float per output pixel, mm, 0 = invalid
  double lastGpuNs() const { return lastGpuNs_; }
  // The last run's dispatches, each timed (project, raster pass or passes, resolve), for the bench.
  const std::vector<KernelTiming>& lastTimings() const { return lastTimings_; }

 private:
  void ensure(Buffer& b, VkDeviceSize bytes, const char* name);
  void recordRaster(class Recorder& rec, const Buffer& verts, const iface::DepthRasterParams& p);

  Context& ctx_;
  std::uint32_t local_;
  Pipeline project_, raster_, resolve_;
  std::optional<Pipeline> raster64_;  // where the device has 64-bit buffer atomics
  Buffer depthIn_, verts_, keys_, planes_, winner_, depthOut_;
  double lastGpuNs_ = 0;
  std::vector<KernelTiming> lastTimings_;
  bool lastWide_ = false;
  std::uint64_t lastPixels_ = 0;
};

}  // namespace dm::engine
