#include "depth_warp.h"

#include "depth_warp_project.spv.h"
#include "depth_warp_raster.spv.h"
#include "depth_warp_raster64.spv.h"
#include "depth_warp_resolve.spv.h"
#include "engine/context.h"
#include "engine/error.h"
#include "engine/grid.h"
#include "engine/recorder.h"

namespace dm::engine {

using namespace dm::iface;

DepthWarp::DepthWarp(Context& ctx)
    : ctx_(ctx),
      local_(pickLocalSize(ctx.limits(), DW_LOCAL_SIZE_DEFAULT, 0)),
      project_(ctx, {"depth_warp_project",
                     depth_warp_project_spirv,
                     {Access::Read, Access::Read, Access::Write},
                     sizeof(DepthProjectParams),
                     {{SPEC_LOCAL_SIZE_X, local_}}}),
      raster_(ctx, {"depth_warp_raster",
                    depth_warp_raster_spirv,
                    {Access::Read, Access::ReadWrite, Access::Write, Access::ReadWrite},
                    sizeof(DepthRasterParams),
                    {{SPEC_LOCAL_SIZE_X, local_}}}),
      resolve_(ctx, {"depth_warp_resolve",
                     depth_warp_resolve_spirv,
                     {Access::Read, Access::Read, Access::Write},
                     sizeof(DepthResolveParams),
                     {{SPEC_LOCAL_SIZE_X, local_}}}) {
  if (ctx.limits().bufferInt64Atomics)
    raster64_.emplace(ctx, KernelSpec{"depth_warp_raster64",
                                      depth_warp_raster64_spirv,
                                      {Access::Read, Access::ReadWrite, Access::Write},
                                      sizeof(DepthRasterParams),
                                      {{SPEC_LOCAL_SIZE_X, local_}}});
}

void DepthWarp::ensure(Buffer& b, VkDeviceSize bytes, const char* name) {
  bytes = std::max<VkDeviceSize>(bytes, 16);
  if (bytes > ctx_.limits().maxStorageBufferRange)
    throw EngineError(std::string("depth_warp: ") + name + " needs " + std::to_string(bytes) +
                      " bytes, more than one storage binding may span (" +
                      std::to_string(ctx_.limits().maxStorageBufferRange) + "); align to a reduced RGB scale");
  if (!b || b.size() != bytes) b = Buffer(ctx_, bytes, MemoryKind::Device, name);
}

void DepthWarp::recordRaster(Recorder& rec, const Buffer& verts, const DepthRasterParams& base) {
  const std::uint64_t triangles =
      base.depth_width < 2 || base.depth_height < 2 ? 0 : 2ull * (base.depth_width - 1) * (base.depth_height - 1);
  const GroupGrid tg = groupGrid((triangles + local_ - 1) / local_, ctx_.limits());
  const std::uint64_t pixels = static_cast<std::uint64_t>(base.out_width) * base.out_height;
  // One pass on 64-bit entries where they fit one binding (lavapipe's 128 MiB holds 16 M pixels), else two.
  lastWide_ = raster64_ && pixels * 8 <= ctx_.limits().maxStorageBufferRange;
  lastPixels_ = pixels;
  ensure(planes_, triangles * sizeof(vec4), "depth-planes");
  DepthRasterParams p = base;
  p.groups_x = tg.x;
  if (lastWide_) {
    ensure(keys_, pixels * 8, "depth-keys");
    rec.fill(keys_, DW_NONE);
    p.pass = 1;
    rec.dispatch(*raster64_, {{&verts}, {&keys_}, {&planes_}}, p, tg, "depth_warp_raster64");
  } else {
    ensure(keys_, pixels * 4, "depth-keys");
    ensure(winner_, pixels * 4, "depth-winner");
    rec.fill(keys_, DW_NONE);
    rec.fill(winner_, DW_NONE);
    for (std::uint32_t pass = 1; pass <= 2; ++pass) {
      p.pass = pass;
      rec.dispatch(raster_, {{&verts}, {&keys_}, {&planes_}, {&winner_}}, p, tg,
                   pass == 1 ? "depth_warp_raster_keys" : "depth_warp_raster_winners");
    }
  }
  const GroupGrid rg = groupGrid(((pixels + 3) / 4 + local_ - 1) / local_, ctx_.limits());
  const DepthResolveParams rp{base.depth_width, base.out_width, base.out_height, rg.x, lastWide_ ? 2u : 1u};
  rec.dispatch(resolve_, {{&planes_}, {lastWide_ ? &keys_ : &winner_}, {&depthOut_}}, rp, rg);
}

std::vector<std::uint32_t> DepthWarp::downloadWinners() const {
  std::vector<std::uint32_t> w(lastPixels_);
  if (lastPixels_ == 0) return w;
  if (!lastWide_) {
    download(ctx_, winner_, w.data(), lastPixels_ * 4);
    return w;
  }
  std::vector<std::uint64_t> keyed(lastPixels_);
  download(ctx_, keys_, keyed.data(), lastPixels_ * 8);
  for (std::uint64_t i = 0; i < lastPixels_; ++i) w[i] = static_cast<std::uint32_t>(keyed[i]);
  return w;
}

void DepthWarp::run(std::span<const std::uint16_t> depth, const Buffer& rays, const DepthProjectParams& pp,
                    float edgeAbsMm, float edgeRel) {
  const std::uint64_t n = static_cast<std::uint64_t>(pp.depth_width) * pp.depth_height;
  if (depth.size() != n)
    throw EngineError("depth_warp: depth image has " + std::to_string(depth.size()) + " pixels, expected " +
                      std::to_string(n));
  if (rays.size() < n * sizeof(vec2)) throw EngineError("depth_warp: the ray map is smaller than the depth image");
  const std::uint64_t pixels = static_cast<std::uint64_t>(pp.out_width) * pp.out_height;
  ensure(depthIn_, (n * 2 + 3) / 4 * 4, "depth-in");
  ensure(verts_, n * sizeof(vec4), "depth-vertices");
  ensure(depthOut_, pixels * 4, "depth-aligned");
  upload(ctx_, depthIn_, depth.data(), depth.size_bytes());
  Recorder rec(ctx_, true);
  const GroupGrid g = groupGrid((n + local_ - 1) / local_, ctx_.limits());
  rec.dispatch(project_, {{&depthIn_}, {&rays, 0, n * sizeof(vec2)}, {&verts_}}, pp, g);
  DepthRasterParams rp{pp.depth_width, pp.depth_height, pp.out_width, pp.out_height, edgeAbsMm, edgeRel, 0, 0};
  recordRaster(rec, verts_, rp);
  rec.submitAndWait();
  lastGpuNs_ = rec.gpuNs();
  lastTimings_ = rec.timings();
}

void DepthWarp::rasterize(const Buffer& vertices, std::uint32_t dw, std::uint32_t dh, std::uint32_t ow,
                          std::uint32_t oh, float edgeAbsMm, float edgeRel) {
  const std::uint64_t pixels = static_cast<std::uint64_t>(ow) * oh;
  ensure(depthOut_, pixels * 4, "depth-aligned");
  Recorder rec(ctx_, true);
  recordRaster(rec, vertices, {dw, dh, ow, oh, edgeAbsMm, edgeRel, 0, 0});
  rec.submitAndWait();
  lastGpuNs_ = rec.gpuNs();
  lastTimings_ = rec.timings();
}

}  // namespace dm::engine
