#include "scale_map.h"

#include "engine/context.h"
#include "engine/error.h"
#include "engine/grid.h"
#include "engine/recorder.h"
#include "scale_map.spv.h"

namespace dm::engine {

using namespace dm::iface;

ScaleMap::ScaleMap(Context& ctx)
    : ctx_(ctx),
      local_(pickLocalSize(ctx.limits(), SM_LOCAL_SIZE_DEFAULT, 0)),
      pipeline_(ctx, {"scale_map",
                      scale_map_spirv,
                      {Access::Read, Access::Read, Access::Write, Access::Write, Access::Write},
                      sizeof(ScaleMapParams),
                      {{SPEC_LOCAL_SIZE_X, local_}}}) {}

void ScaleMap::run(const Buffer& depth, const Buffer& rays, const ScaleMapParams& params) {
  const std::uint64_t n = static_cast<std::uint64_t>(params.width) * params.height;
  if (depth.size() < n * 4 || rays.size() < n * sizeof(vec2))
    throw EngineError("scale_map: buffers smaller than the image");
  for (Buffer* b : {&sx_, &sy_, &area_})
    if (!*b || b->size() != std::max<std::uint64_t>(n * 4, 16))
      *b = Buffer(ctx_, std::max<std::uint64_t>(n * 4, 16), MemoryKind::Device, "scale-map");
  // One thread per block of a lattice of pixels, or of quads where rows and the step are whole quads (see
  // shaders/scale_map.comp).
  const std::uint64_t k = std::max(params.step, 1u);
  const bool quads = params.width % 4 == 0 && k % 4 == 0;
  const std::uint64_t latticeRows = (params.height + k - 1) / k;
  const std::uint64_t kq = k / 4, quadCols = (params.width / 4 + kq - 1) / std::max<std::uint64_t>(kq, 1);
  // The quad walk's blocks: as few as SM_QUAD_ROWS_MAX rows allow, the lattice's rows spread evenly over them
  // (34 rows in 3 blocks of 12, not 3 of 12 and one of 1 row).
  const std::uint64_t quadBlocksY = std::max<std::uint64_t>((latticeRows + SM_QUAD_ROWS_MAX - 1) / SM_QUAD_ROWS_MAX, 1);
  const std::uint64_t quadRows = std::max<std::uint64_t>((latticeRows + quadBlocksY - 1) / quadBlocksY, 1);
  const std::uint64_t threads = quads ? kq * k * ((quadCols + SM_QUAD_COLS - 1) / SM_QUAD_COLS) * quadBlocksY
                                      : k * k * (((params.width + k - 1) / k + SM_BLOCK_COLS - 1) / SM_BLOCK_COLS) *
                                            ((latticeRows + SM_BLOCK_ROWS - 1) / SM_BLOCK_ROWS);
  if (threads > 0xffffffffull) throw EngineError("scale_map: step " + std::to_string(k) + " too large for the image");
  const GroupGrid g = groupGrid((threads + local_ - 1) / local_, ctx_.limits());
  ScaleMapParams p = params;
  p.groups_x = g.x;
  p.quads = quads ? 1u : 0u;
  p.quad_rows = static_cast<std::uint32_t>(quadRows);
  Recorder rec(ctx_, true);
  rec.dispatch(pipeline_, {{&depth, 0, n * 4}, {&rays, 0, n * sizeof(vec2)}, {&sx_}, {&sy_}, {&area_}}, p, g);
  rec.submitAndWait();
  lastGpuNs_ = rec.gpuNs();
}

}  // namespace dm::engine
