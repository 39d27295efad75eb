// The recorder's checks on every dispatch, and barriers placed from buffer access (sync validation is on in
// the tests, so a missing barrier between dependent dispatches is a validation error here).
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <numeric>
#include <vector>

#include "copy.spv.h"
#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/error.h"
#include "engine/pipeline.h"
#include "engine/recorder.h"
#include "iface/copy.h"
#include "support/gpu.h"

using namespace dm::engine;
using namespace dm::iface;
using Catch::Matchers::ContainsSubstring;

namespace {
Pipeline copyPipeline(Context& ctx) {
  return Pipeline(ctx,
                  {"copy", copy_spirv, {Access::Read, Access::Write}, sizeof(CopyParams), {{SPEC_LOCAL_SIZE_X, 64}}});
}
}  // namespace

TEST_CASE("a dispatch with the wrong binding count or parameter size throws and says why", "[engine][dispatch]") {
  Context& ctx = dm::test::gpu();
  Pipeline p = copyPipeline(ctx);
  Buffer a(ctx, 1024, MemoryKind::Device, "a");
  Buffer b(ctx, 1024, MemoryKind::Device, "b");
  Recorder rec(ctx);
  const CopyParams params{64, 1};
  CHECK_THROWS_WITH(rec.dispatch(p, {{&a}}, params, groupGrid(1, ctx.limits())),
                    ContainsSubstring("kernel copy: dispatch with 1 bindings, the pipeline declares 2"));
  CHECK_THROWS_WITH(rec.dispatch(p, {{&a}, {&b}, {&a}}, params, groupGrid(1, ctx.limits())),
                    ContainsSubstring("3 bindings"));
  const std::uint64_t wrong[3] = {};
  CHECK_THROWS_WITH(rec.dispatch(p, {{&a}, {&b}}, wrong, groupGrid(1, ctx.limits())),
                    ContainsSubstring("24 bytes of parameters, the pipeline declares 8"));
  CHECK_THROWS_WITH(rec.dispatch(p, {{&a, 4}, {&b}}, params, groupGrid(1, ctx.limits())),
                    ContainsSubstring("not a multiple of the device's storage offset alignment"));
  CHECK_THROWS_WITH(rec.dispatch(p, {{&a, 0, 2048}, {&b}}, params, groupGrid(1, ctx.limits())),
                    ContainsSubstring("overruns buffer 'a'"));
  CHECK_THROWS_WITH(rec.dispatch(p, {{nullptr}, {&b}}, params, groupGrid(1, ctx.limits())),
                    ContainsSubstring("has no buffer"));
  rec.submitAndWait();
  CHECK_THROWS_WITH(rec.dispatch(p, {{&a}, {&b}}, params, groupGrid(1, ctx.limits())),
                    ContainsSubstring("after submitAndWait"));
}

TEST_CASE("dependent dispatches in one recording get their barriers", "[engine][dispatch]") {
  Context& ctx = dm::test::gpu();
  Pipeline p = copyPipeline(ctx);
  const std::uint32_t n = 4099;  // vec4 elements, odd
  std::vector<float> data(n * 4);
  std::iota(data.begin(), data.end(), 0.0f);
  Buffer a = deviceBufferFrom<float>(ctx, data, "a");
  Buffer b(ctx, n * 16, MemoryKind::Device, "b");
  Buffer c(ctx, n * 16, MemoryKind::Device, "c");
  const std::uint32_t groups = (n + 64 * COPY_ITEMS_PER_THREAD - 1) / (64 * COPY_ITEMS_PER_THREAD);
  const GroupGrid grid = groupGrid(groups, ctx.limits());
  const CopyParams params{n, grid.x};
  Recorder rec(ctx, true);
  rec.dispatch(p, {{&a}, {&b}}, params, grid, "a->b");  // writes b
  rec.dispatch(p, {{&b}, {&c}}, params, grid, "b->c");  // reads b (RAW), writes c
  rec.dispatch(p, {{&c}, {&a}}, params, grid, "c->a");  // reads c (RAW), writes a (WAR on a)
  rec.fill(b, 0);                                       // transfer write after shader read (WAR)
  rec.copy(a, b, n * 16);                               // transfer read of a shader write (RAW)
  rec.submitAndWait();
  std::vector<float> back(data.size());
  download(ctx, b, back.data(), back.size() * 4);
  CHECK(back == data);
  REQUIRE(rec.timings().size() == 3);
  CHECK(rec.timings()[1].label == "b->c");
  for (const auto& t : rec.timings()) CHECK(t.ns > 0);
}
