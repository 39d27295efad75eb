#include "engine/grid.h"

#include <catch2/catch_test_macros.hpp>

#include "engine/context.h"
#include "engine/error.h"

using namespace dm::engine;

namespace {
DeviceLimits lavapipeLike() {
  DeviceLimits l;
  l.maxStorageBufferRange = 128ull << 20;
  l.minStorageBufferOffsetAlignment = 16;
  l.maxWorkGroupCount = {65535, 65535, 65535};
  l.maxWorkGroupSize = {1024, 1024, 64};
  l.maxWorkGroupInvocations = 1024;
  l.maxSharedMemoryBytes = 32768;
  return l;
}
}  // namespace

TEST_CASE("group grids stay within the device's per-dimension count", "[engine][grid]") {
  const DeviceLimits l = lavapipeLike();
  CHECK(groupGrid(0, l).total == 0);
  const GroupGrid small = groupGrid(1000, l);
  CHECK((small.x == 1000 && small.y == 1));
  for (std::uint64_t groups : {65535ull, 65536ull, 200000ull, 65535ull * 65535ull}) {
    const GroupGrid g = groupGrid(groups, l);
    CHECK(g.x <= 65535u);
    CHECK(g.y <= 65535u);
    CHECK(static_cast<std::uint64_t>(g.x) * g.y >= groups);
    CHECK(static_cast<std::uint64_t>(g.x) * (g.y - 1) < groups);  // no row of pure padding
  }
  CHECK_THROWS_AS(groupGrid(65535ull * 65535ull + 1, l), EngineError);
}

TEST_CASE("chunks respect the binding range and the granule", "[engine][grid]") {
  DeviceLimits l = lavapipeLike();
  CHECK(chunks(0, 4, 2048, l).empty());
  const auto one = chunks(1000, 4, 2048, l);
  REQUIRE(one.size() == 1);
  CHECK((one[0].first == 0 && one[0].count == 1000));

  // 200 MiB of floats against a 128 MiB range.
  const std::uint64_t n = (200ull << 20) / 4;
  const auto parts = chunks(n, 4, 2048, l);
  REQUIRE(parts.size() == 2);
  std::uint64_t next = 0;
  for (const Chunk& c : parts) {
    CHECK(c.first == next);
    CHECK(c.first % 2048 == 0);
    CHECK(c.count * 4 <= l.maxStorageBufferRange);
    next += c.count;
  }
  CHECK(next == n);

  l.maxStorageBufferRange = 1000;  // smaller than one granule of 2048 floats
  CHECK_THROWS_AS(chunks(n, 4, 2048, l), EngineError);
}

TEST_CASE("local sizes halve until they fit invocations and shared memory", "[engine][grid]") {
  DeviceLimits l = lavapipeLike();
  CHECK(pickLocalSize(l, 256, 28) == 256);
  l.maxSharedMemoryBytes = 4096;
  CHECK(pickLocalSize(l, 256, 28) == 128);
  l.maxWorkGroupInvocations = 64;
  CHECK(pickLocalSize(l, 256, 0) == 64);
}
