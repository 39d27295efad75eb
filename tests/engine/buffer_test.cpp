#include "engine/buffer.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <numeric>
#include <vector>

#include "engine/context.h"
#include "engine/error.h"
#include "engine/kernels/copy.h"
#include "support/gpu.h"

using namespace dm::engine;
using Catch::Matchers::ContainsSubstring;

TEST_CASE("buffers round-trip through upload and download, mapped or staged", "[engine][buffer]") {
  const bool staged = GENERATE(false, true);
  ContextOptions o;
  o.forceStaging = staged;
  auto ctx = dm::test::makeContext(o);
  for (std::size_t n : {1u, 3u, 4097u, 1000003u}) {
    std::vector<std::uint32_t> data(n);
    std::iota(data.begin(), data.end(), 17u);
    Buffer b(*ctx, n * 4, MemoryKind::Device, "roundtrip");
    CHECK(b.mapped() == (!staged && b.mapped()));
    if (staged) CHECK_FALSE(b.mapped());
    upload(*ctx, b, data.data(), n * 4);
    std::vector<std::uint32_t> back(n, 0);
    download(*ctx, b, back.data(), n * 4);
    CHECK(back == data);
    // A partial range at an offset.
    if (n > 8) {
      const std::uint32_t patch[3] = {1, 2, 3};
      upload(*ctx, b, patch, sizeof patch, 8);
      std::uint32_t got[3] = {};
      download(*ctx, b, got, sizeof got, 8);
      CHECK((got[0] == 1 && got[1] == 2 && got[2] == 3));
    }
  }
  Buffer small(*ctx, 16, MemoryKind::Device, "small");
  std::uint32_t x[8] = {};
  CHECK_THROWS_WITH(upload(*ctx, small, x, sizeof x), ContainsSubstring("overruns buffer 'small'"));
  CHECK_THROWS_AS(Buffer(*ctx, 0, MemoryKind::Device, "zero"), EngineError);
}

TEST_CASE("buffers are move-only with one owner", "[engine][buffer]") {
  Context& ctx = dm::test::gpu();
  Buffer a(ctx, 64, MemoryKind::Upload, "a");
  const VkBuffer h = a.handle();
  Buffer b = std::move(a);
  CHECK(b.handle() == h);
  CHECK_FALSE(static_cast<bool>(a));  // NOLINT(bugprone-use-after-move): moved-from is empty by contract
  b.map<float>()[3] = 2.5f;
  CHECK(b.map<float>()[3] == 2.5f);
  CHECK_THROWS_WITH(Buffer(ctx, 6, MemoryKind::Upload, "odd").map<float>(), ContainsSubstring("whole number"));
}

TEST_CASE("a buffer larger than the storage-buffer range round-trips and copies in chunks", "[engine][buffer][large]") {
  Context& ctx = dm::test::gpu();
  const std::size_t bytes = (200ull << 20) + 48;  // 200 MiB + 3 vec4: above lavapipe's 128 MiB binding limit
  REQUIRE(bytes > ctx.limits().maxStorageBufferRange);
  std::vector<std::uint32_t> data(bytes / 4);
  std::uint32_t s = 12345;
  for (auto& v : data) v = s = s * 1664525u + 1013904223u;
  Buffer src(ctx, bytes, MemoryKind::Device, "big-src");
  Buffer dst(ctx, bytes, MemoryKind::Device, "big-dst");
  upload(ctx, src, data.data(), bytes);
  CopyKernel copy(ctx);
  copy.run(src, dst, bytes);
  std::vector<std::uint32_t> back(data.size(), 0);
  download(ctx, dst, back.data(), bytes);
  CHECK(back == data);
}
