#include "copy.h"

#include <numeric>

#include "copy.spv.h"
#include "engine/context.h"
#include "engine/error.h"
#include "engine/grid.h"
#include "engine/recorder.h"
#include "iface/copy.h"

namespace dm::engine {

using namespace dm::iface;

CopyKernel::CopyKernel(Context& ctx)
    : ctx_(ctx),
      local_(pickLocalSize(ctx.limits(), COPY_LOCAL_SIZE_DEFAULT, 0)),
      pipeline_(
          ctx, {"copy", copy_spirv, {Access::Read, Access::Write}, sizeof(CopyParams), {{SPEC_LOCAL_SIZE_X, local_}}}) {
}

void CopyKernel::run(const Buffer& src, const Buffer& dst, VkDeviceSize bytes) {
  if (bytes % 16 != 0) throw EngineError("copy: " + std::to_string(bytes) + " bytes is not a whole number of vec4");
  if (bytes > src.size() || bytes > dst.size())
    throw EngineError("copy: " + std::to_string(bytes) + " bytes overrun a buffer");
  lastGpuNs_ = 0;
  const std::uint64_t elements = bytes / 16;
  if (elements == 0) return;
  const DeviceLimits& lim = ctx_.limits();
  const std::uint64_t block = static_cast<std::uint64_t>(local_) * COPY_ITEMS_PER_THREAD;
  const std::uint64_t align = lim.minStorageBufferOffsetAlignment;
  const std::uint64_t granule = lcm64(block, align / std::gcd<std::uint64_t>(align, 16));
  Recorder rec(ctx_, true);
  for (const Chunk& c : chunks(elements, 16, granule, lim)) {
    const GroupGrid grid = groupGrid((c.count + block - 1) / block, lim);
    const CopyParams p{static_cast<std::uint32_t>(c.count), grid.x};
    rec.dispatch(pipeline_, {{&src, c.first * 16, c.count * 16}, {&dst, c.first * 16, c.count * 16}}, p, grid);
  }
  rec.submitAndWait();
  lastGpuNs_ = rec.gpuNs();
}

}  // namespace dm::engine
