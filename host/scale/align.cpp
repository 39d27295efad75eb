#include "align.h"

#include <cmath>
#include <stdexcept>

#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/depth_warp.h"
#include "engine/kernels/scale_map.h"
#include "kernels-ref/depth_warp.h"
#include "kernels-ref/scale_map.h"

namespace dm::scale {

using iface::vec2;
using iface::vec4;

std::vector<vec2> rayMap(const geom::Camera& cam) {
  std::vector<vec2> out(static_cast<std::size_t>(cam.width) * cam.height);
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const auto r = cam.unproject(Eigen::Vector2d(u, v));
      out[static_cast<std::size_t>(v) * cam.width + u] =
          r ? vec2{static_cast<float>(r->x()), static_cast<float>(r->y())} : vec2{NAN, NAN};
    }
  return out;
}

iface::DepthProjectParams projectParams(const geom::Camera& d, const geom::Camera& o, const geom::Pose& T,
                                        double scale) {
  iface::DepthProjectParams p{};
  auto row = [&](int r) {
    return vec4{static_cast<float>(T.R(r, 0)), static_cast<float>(T.R(r, 1)), static_cast<float>(T.R(r, 2)), 0};
  };
  p.r0 = row(0);
  p.r1 = row(1);
  p.r2 = row(2);
  p.t = vec4{static_cast<float>(T.t.x()), static_cast<float>(T.t.y()), static_cast<float>(T.t.z()),
             static_cast<float>(scale)};
  p.intr = vec4{static_cast<float>(o.fx), static_cast<float>(o.fy), static_cast<float>(o.cx), static_cast<float>(o.cy)};
  p.dist0 = vec4{static_cast<float>(o.dist[0]), static_cast<float>(o.dist[1]), static_cast<float>(o.dist[2]),
                 static_cast<float>(o.dist[3])};
  p.dist1 = vec4{static_cast<float>(o.dist[4]), static_cast<float>(o.dist[5]), static_cast<float>(o.dist[6]),
                 static_cast<float>(o.dist[7])};
  p.depth_width = static_cast<std::uint32_t>(d.width);
  p.depth_height = static_cast<std::uint32_t>(d.height);
  p.out_width = static_cast<std::uint32_t>(o.width);
  p.out_height = static_cast<std::uint32_t>(o.height);
  return p;
}

Aligner::Aligner(engine::Context* ctx, const geom::Camera& depth, const geom::Camera& rgb, const geom::Pose& depthToRgb,
                 double depthScaleMm, const AlignOptions& o)
    : ctx_(ctx), depthCam_(depth), out_(rgb.scaled(o.outScale)), options_(o) {
  if (options_.edgeRel <= 0)
    options_.edgeRel = static_cast<float>(std::sqrt(2.0) * std::tan(80.0 * M_PI / 180) / depth.fx);
  depth.check("depth camera");
  rgb.check("RGB camera");
  if (!(o.outScale > 0 && o.outScale <= 1)) throw std::invalid_argument("align: output scale must be in (0, 1]");
  if (!(depthScaleMm > 0)) throw std::invalid_argument("align: depth scale must be > 0 mm per unit");
  project_ = projectParams(depth, out_, depthToRgb, depthScaleMm);
  // Difference baseline: four depth pixels, in output pixels. Over one, the depth noise of a ToF sensor tilts
  // the normals by ~10 degrees at random, and 1/cos inflates the area by ~2 % (measured at 600 mm with the
  // Femto Bolt-like noise); the bias falls with the square of the baseline.
  const double depthPx = std::max(1.0, out_.fx / depth.fx);
  const std::uint32_t step =
      o.areaStep > 0 ? o.areaStep : static_cast<std::uint32_t>(std::max(1.0, std::round(4 * depthPx)));
  // A neighbour `step` pixels away on a surface at the steepest accepted incidence differs in depth in
  // proportion to the baseline: the relative edge margin grows with it.
  const float scaleEdgeRel = options_.edgeRel * static_cast<float>(std::max(1.0, step / depthPx));
  scale_ = {static_cast<std::uint32_t>(out_.width),
            static_cast<std::uint32_t>(out_.height),
            static_cast<float>(out_.fx),
            static_cast<float>(out_.fy),
            options_.edgeAbsMm,
            scaleEdgeRel,
            0,
            step};
  depthRays_ = rayMap(depth);
  outRays_ = rayMap(out_);
  if (ctx_) {
    depthRaysGpu_ = std::make_unique<engine::Buffer>(engine::deviceBufferFrom<vec2>(*ctx_, depthRays_, "depth-rays"));
    outRaysGpu_ = std::make_unique<engine::Buffer>(engine::deviceBufferFrom<vec2>(*ctx_, outRays_, "rgb-rays"));
    warp_ = std::make_unique<engine::DepthWarp>(*ctx_);
    map_ = std::make_unique<engine::ScaleMap>(*ctx_);
  }
}

Aligner::~Aligner() = default;

AlignedFrame Aligner::align(std::span<const std::uint16_t> depth) {
  if (depth.size() != depthRays_.size())
    throw std::invalid_argument("align: depth image has " + std::to_string(depth.size()) +
                                " pixels, the depth camera " + std::to_string(depthCam_.width) + "x" +
                                std::to_string(depthCam_.height));
  AlignedFrame f;
  f.width = out_.width;
  f.height = out_.height;
  const std::size_t n = static_cast<std::size_t>(f.width) * f.height;
  if (!ctx_) {
    const auto verts = ref::depthProject(project_, depth, depthRays_);
    auto r = ref::depthRaster({project_.depth_width, project_.depth_height, project_.out_width, project_.out_height,
                               options_.edgeAbsMm, options_.edgeRel, 0, 0},
                              verts);
    auto m = ref::scaleMap(scale_, r.depth, outRays_);
    f.depth = std::move(r.depth);
    f.sx = std::move(m.sx);
    f.sy = std::move(m.sy);
    f.area = std::move(m.area);
    return f;
  }
  warp_->run(depth, *depthRaysGpu_, project_, options_.edgeAbsMm, options_.edgeRel);
  map_->run(warp_->alignedDepth(), *outRaysGpu_, scale_);
  f.depth.resize(n);
  f.sx.resize(n);
  f.sy.resize(n);
  f.area.resize(n);
  engine::download(*ctx_, warp_->alignedDepth(), f.depth.data(), n * 4);
  engine::download(*ctx_, map_->sx(), f.sx.data(), n * 4);
  engine::download(*ctx_, map_->sy(), f.sy.data(), n * 4);
  engine::download(*ctx_, map_->area(), f.area.data(), n * 4);
  return f;
}

}  // namespace dm::scale
