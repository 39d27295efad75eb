#include "align.h"

#include <cmath>
#include <stdexcept>

namespace dm::scale {

using iface::vec2;
using iface::vec4;

std::vector<vec2> rayMap(const geom::Camera& cam) {
  std::vector<vec2> out(static_cast<std::size_t>(cam.width) * cam.height);
#pragma omp parallel for schedule(static)
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const auto r = cam.unproject(Eigen::Vector2d(u, v));
      out[static_cast<std::size_t>(v) * cam.width + u] =
          r ? vec2{static_cast<float>(r->x()), static_cast<float>(r->y())} : vec2{NAN, NAN};
    }
  return out;
}

std::uint32_t areaStep(double depthPx) {
  // Over one depth pixel, the depth noise of a ToF sensor tilts the normals by ~10 degrees at random, and
  // 1/cos inflates the area by ~2 % (measured at 600 mm with the Femto Bolt-like noise); the bias falls with
  // the square of the baseline. Four depth pixels; 4 * round rather than round(4 *) keeps it whole quads.
  return 4u * static_cast<std::uint32_t>(std::max(1.0, std::round(depthPx)));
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

AlignedFrame withScales(int width, int height, DepthAndArea maps, float fx, float fy, std::span<const vec2> rays) {
  const std::size_t n = static_cast<std::size_t>(width) * height;
  if (maps.depth.size() != n || maps.area.size() != n || rays.size() != n)
    throw std::invalid_argument("align: maps of " + std::to_string(maps.depth.size()) + " pixels for a " +
                                std::to_string(width) + "x" + std::to_string(height) + " image");
  AlignedFrame f;
  f.width = width;
  f.height = height;
  f.sx.assign(n, NAN);
  f.sy.assign(n, NAN);
  for (std::size_t i = 0; i < n; ++i) {
    const float d = maps.depth[i];
    if (!(d > 0.0f) || std::isnan(rays[i].x)) continue;
    f.sx[i] = d / fx;
    f.sy[i] = d / fy;
  }
  f.depth = std::move(maps.depth);
  f.area = std::move(maps.area);
  return f;
}

Aligner::Aligner(Backend& backend, const geom::Camera& depth, const geom::Camera& rgb, const geom::Pose& depthToRgb,
                 double depthScaleMm, const AlignOptions& options)
    : depthCam_(depth), out_(rgb.scaled(options.outScale)) {
  AlignOptions o = options;
  if (o.edgeRel <= 0) o.edgeRel = static_cast<float>(std::sqrt(2.0) * std::tan(80.0 * M_PI / 180) / depth.fx);
  depth.check("depth camera");
  rgb.check("RGB camera");
  if (!(o.outScale > 0 && o.outScale <= 1)) throw std::invalid_argument("align: output scale must be in (0, 1]");
  if (!(depthScaleMm > 0)) throw std::invalid_argument("align: depth scale must be > 0 mm per unit");
  params_.project = projectParams(depth, out_, depthToRgb, depthScaleMm);
  params_.edgeAbsMm = o.edgeAbsMm;
  params_.edgeRel = o.edgeRel;
  const double depthPx = std::max(1.0, out_.fx / depth.fx);
  const std::uint32_t step = o.areaStep > 0 ? o.areaStep : areaStep(depthPx);
  // A neighbour `step` pixels away on a surface at the steepest accepted incidence differs in depth in
  // proportion to the baseline: the relative edge margin grows with it.
  const float scaleEdgeRel = o.edgeRel * static_cast<float>(std::max(1.0, step / depthPx));
  params_.scale = {static_cast<std::uint32_t>(out_.width),
                   static_cast<std::uint32_t>(out_.height),
                   static_cast<float>(out_.fx),
                   static_cast<float>(out_.fy),
                   o.edgeAbsMm,
                   scaleEdgeRel,
                   0,
                   step,
                   out_.hasDistortion() ? 1u : 0u};
  depthRays_ = rayMap(depth);
  outRays_ = rayMap(out_);
  kernel_ = backend.align(params_, depthRays_, outRays_);
}

DepthAndArea Aligner::alignMaps(std::span<const std::uint16_t> depth) {
  if (depth.size() != depthRays_.size())
    throw std::invalid_argument("align: depth image has " + std::to_string(depth.size()) +
                                " pixels, the depth camera " + std::to_string(depthCam_.width) + "x" +
                                std::to_string(depthCam_.height));
  return kernel_->run(depth);
}

AlignedFrame Aligner::withScales(DepthAndArea maps) const {
  return scale::withScales(out_.width, out_.height, std::move(maps), params_.scale.fx, params_.scale.fy, outRays_);
}

AlignedFrame Aligner::align(std::span<const std::uint16_t> depth) { return withScales(alignMaps(depth)); }

}  // namespace dm::scale
