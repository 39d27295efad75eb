#include "area_integrate.h"

#include <cmath>
#include <numeric>

#include "area_integrate.spv.h"
#include "engine/context.h"
#include "engine/error.h"
#include "engine/grid.h"
#include "engine/recorder.h"
#include "kernels-ref/area_integrate.h"

namespace dm::engine {

using namespace dm::iface;

namespace {
constexpr std::uint32_t kSharedBytesPerInvocation = 4 + 4 + 4 + 16;  // s_sum, s_count, s_valid, s_box (upper bound)

KernelSpec spec(std::uint32_t local) {
  return {"area_integrate",
          area_integrate_spirv,
          {Access::Read, Access::Read, Access::Read, Access::Write},
          sizeof(AreaParams),
          {{SPEC_LOCAL_SIZE_X, local}}};
}
}  // namespace

AreaIntegrate::AreaIntegrate(Context& ctx)
    : ctx_(ctx),
      local_(pickLocalSize(ctx.limits(), AREA_LOCAL_SIZE_DEFAULT, kSharedBytesPerInvocation)),
      pipeline_(ctx, spec(local_)),
      dummy_(ctx, 16, MemoryKind::Device, "area-dummy-labels") {}

double AreaIntegrate::sumTolerance() const {
  return (AREA_ITEMS_PER_THREAD * AREA_QUAD + local_) * std::ldexp(1.0, -24);
}

Buffer rasterBuffer(Context& ctx, std::span<const std::uint16_t> raster, const std::string& name) {
  const VkDeviceSize bytes = std::max<VkDeviceSize>((raster.size_bytes() + 3) / 4 * 4, 16);
  Buffer b(ctx, bytes, MemoryKind::Device, name);
  if (!raster.empty()) upload(ctx, b, raster.data(), raster.size_bytes());
  return b;
}

AreaResult AreaIntegrate::run(const AreaImage& image, const AreaQuery& query) {
  ref::checkAreaImage(image);
  if (image.map.empty()) return {};
  Buffer map = deviceBufferFrom(ctx_, image.map, "area-map");
  Buffer raster = rasterBuffer(ctx_, image.raster, "area-raster");
  Buffer labels;
  if (!image.labels.empty()) labels = deviceBufferFrom(ctx_, image.labels, "area-labels");
  return run(map, raster, image.labels.empty() ? nullptr : &labels, image.width, image.height, query);
}

AreaResult AreaIntegrate::run(const Buffer& map, const Buffer& raster, const Buffer* labels, std::uint32_t width,
                              std::uint32_t height, const AreaQuery& query) {
  const std::uint64_t pixels = static_cast<std::uint64_t>(width) * height;
  lastGpuNs_ = 0;
  if (pixels == 0) return {};
  if (query.useLabel && !labels) throw EngineError("area_integrate: a label was asked for but no label buffer given");
  if (map.size() < pixels * 4 || raster.size() < (pixels * 2 + 3) / 4 * 4 || (labels && labels->size() < pixels * 4))
    throw EngineError("area_integrate: buffers are smaller than " + std::to_string(width) + "x" +
                      std::to_string(height));

  const DeviceLimits& lim = ctx_.limits();
  const std::uint64_t block = static_cast<std::uint64_t>(local_) * AREA_ITEMS_PER_THREAD * AREA_QUAD;  // pixels
  const std::uint64_t align = lim.minStorageBufferOffsetAlignment;
  // Chunk starts: whole quads, and aligned byte offsets for the 4-byte and the 2-byte bindings. A chunk's last
  // work group may be partial; each chunk has its own groups.
  std::uint64_t granule = lcm64(AREA_QUAD, align / std::gcd<std::uint64_t>(align, 4));
  granule = lcm64(granule, lcm64(align / std::gcd<std::uint64_t>(align, 2), 2));
  const auto parts = chunks(pixels, 4, granule, lim);

  std::uint64_t totalGroups = 0;
  for (const Chunk& c : parts) totalGroups += (c.count + block - 1) / block;
  const VkDeviceSize partialBytes = totalGroups * sizeof(AreaPartial);
  if (!partials_ || partials_.size() < partialBytes)
    partials_ = Buffer(ctx_, partialBytes, MemoryKind::Readback, "area-partials");

  Recorder rec(ctx_, true);
  std::uint64_t partialFirst = 0;
  for (const Chunk& c : parts) {
    const std::uint64_t groups = (c.count + block - 1) / block;
    const GroupGrid grid = groupGrid(groups, lim);
    AreaParams p{};
    p.width = width;
    p.chunk_first = static_cast<std::uint32_t>(c.first);
    p.chunk_count = static_cast<std::uint32_t>(c.count);
    p.class_mask = query.classMask;
    p.use_labels = query.useLabel ? 1u : 0u;
    p.label_id = query.label;
    p.groups_x = grid.x;
    p.partial_first = static_cast<std::uint32_t>(partialFirst);
    p.inv_width = 1.0f / static_cast<float>(width);
    const VkDeviceSize rasterOffset = c.first * 2;
    const VkDeviceSize rasterRange = std::min<VkDeviceSize>((c.count * 2 + 3) / 4 * 4, raster.size() - rasterOffset);
    const Binding labelBinding = labels ? Binding{labels, c.first * 4, c.count * 4} : Binding{&dummy_};
    rec.dispatch(pipeline_,
                 {{&map, c.first * 4, c.count * 4},
                  {&raster, rasterOffset, rasterRange},
                  labelBinding,
                  {&partials_}},  // whole buffer: the shader adds partial_first (offsets need no alignment)
                 p, grid);
    partialFirst += groups;
  }
  rec.submitAndWait();
  lastGpuNs_ = rec.gpuNs();

  AreaResult r;
  const auto partials = partials_.map<AreaPartial>();
  for (std::uint64_t g = 0; g < totalGroups; ++g) {
    const AreaPartial& a = partials[g];
    if (a.count == 0) continue;
    r.sum += static_cast<double>(a.sum);
    r.count += a.count;
    r.validCount += a.valid_count;
    r.minX = std::min(r.minX, a.min_x);
    r.minY = std::min(r.minY, a.min_y);
    r.maxX = std::max(r.maxX, a.max_x);
    r.maxY = std::max(r.maxY, a.max_y);
  }
  return r;
}

}  // namespace dm::engine
