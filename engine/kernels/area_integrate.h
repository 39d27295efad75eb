// GPU wrapper of the area_integrate kernel (contract: shaders/iface/area_integrate.h; twin:
// kernels-ref/area_integrate.h). Images larger than the storage-buffer range are integrated in chunks.
//
// Agreement with the reference: count, validCount and the bounding box are exact. The sum is float inside
// a work group and double across groups. Inside a group a value passes through at most ITEMS * QUAD
// sequential additions in its thread, then at most (subgroup size - 1) in subgroupAdd (its order is the driver's) and
// (number of subgroups - 1) when thread 0 adds the subgroups: at most ITEMS * QUAD + local size additions, each
// rounding by at most 2^-24 of a partial sum bounded by Σ|value|. So |gpu - ref| <= (ITEMS * QUAD + local size)
// * 2^-24 * Σ|value| over the region, on any subgroup size.
#pragma once
#include <cstdint>

#include "engine/buffer.h"
#include "engine/pipeline.h"
#include "iface/area_integrate.h"

namespace dm::engine {

class Context;

class AreaIntegrate {
 public:
  explicit AreaIntegrate(Context& ctx);

  // Inputs on the device: `map` float per pixel, `raster` uint16 per pixel (buffer padded to 4 bytes),
  // `labels` int32 per pixel or null.
  iface::AreaResult run(const Buffer& map, const Buffer& raster, const Buffer* labels, std::uint32_t width,
                        std::uint32_t height, const iface::AreaQuery& query);
  // Uploads the host image, then runs.
  iface::AreaResult run(const iface::AreaImage& image, const iface::AreaQuery& query);

  std::uint32_t localSize() const { return local_; }
  double lastGpuNs() const { return lastGpuNs_; }  // timestamps of the last run (0 without timestamps)
  // Relative tolerance factor of the sum, see above: tolerance = sumTolerance() * Σ|value|.
  double sumTolerance() const;

 private:
  Context& ctx_;
  std::uint32_t local_;
  Pipeline pipeline_;
  Buffer dummy_;
  Buffer partials_;
  double lastGpuNs_ = 0;
};

// Uploads a uint16 raster into a buffer whose size is padded to whole 32-bit words.
Buffer rasterBuffer(Context& ctx, std::span<const std::uint16_t> raster, const std::string& name);

}  // namespace dm::engine
