// GPU wrapper of scale_map (contract: shaders/iface/scale_map.h; twin: kernels-ref/scale_map.h).
// Agreement: sx and sy within 1 ulp (one division); the area within 1e-5 relative (float cross product of
// float differences vs double in the reference); invalid pixels (NaN) identical.
#pragma once
#include "engine/buffer.h"
#include "engine/pipeline.h"
#include "iface/scale_map.h"

namespace dm::engine {

class Context;

class ScaleMap {
 public:
  explicit ScaleMap(Context& ctx);
  // `depth`: float per pixel (e.g. DepthWarp::alignedDepth()); `rays`: vec2 per pixel of the RGB camera.
  void run(const Buffer& depth, const Buffer& rays, const iface::ScaleMapParams& params);
  const Buffer& sx() const { return sx_; }
  const Buffer& sy() const { return sy_; }
  const Buffer& area() const { return area_; }
  double lastGpuNs() const { return lastGpuNs_; }

 private:
  Context& ctx_;
  std::uint32_t local_;
  Pipeline pipeline_;
  Buffer sx_, sy_, area_;
  double lastGpuNs_ = 0;
};

}  // namespace dm::engine
