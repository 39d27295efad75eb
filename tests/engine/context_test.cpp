#include "engine/context.h"

#include <unistd.h>

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "engine/kernels/area_integrate.h"
#include "support/gpu.h"

using namespace dm::engine;
using Catch::Matchers::ContainsSubstring;

TEST_CASE("enumeration lists the devices with their limits", "[engine][context]") {
  Context& ctx = dm::test::gpu();
  const auto devices = Context::enumerate();
  REQUIRE(!devices.empty());
  bool found = false;
  for (const auto& d : devices) {
    INFO(d.name);
    if (!d.usable) continue;
    CHECK(d.limits.subgroupSize >= 1);
    CHECK(d.limits.maxSharedMemoryBytes >= 16384);  // Vulkan's guaranteed minimum
    CHECK(d.limits.deviceStorageBufferRange >= (1u << 27));
    CHECK(d.limits.maxWorkGroupCount[0] >= 65535);
    CHECK(d.limits.maxPushConstantsSize >= 128);
    CHECK(d.computeQueueFamily != UINT32_MAX);
    found |= d.name == ctx.info().name;
  }
  CHECK(found);
  CHECK_THAT(ctx.choiceReason(), ContainsSubstring(ctx.info().name));
  CHECK(ctx.validationEnabled());
}

TEST_CASE("lavapipe is found when asked for by name", "[engine][context]") {
  dm::test::gpu();
  ContextOptions o;
  o.device = "lavapipe";
  auto ctx = dm::test::makeContext(o);
  CHECK(ctx->info().kind == DeviceKind::Cpu);
  CHECK(ctx->limits().timestampValidBits > 0);  // lavapipe has timestamps; the benchmark relies on them
}

TEST_CASE("the binding-range override lowers the range the kernels see", "[engine][context]") {
  ContextOptions o;
  o.maxBindingBytes = 1 << 20;
  o.maxGroupsX = 7;
  auto ctx = dm::test::makeContext(o);
  CHECK(ctx->limits().maxStorageBufferRange == (1u << 20));
  CHECK(ctx->limits().deviceStorageBufferRange >= (1u << 27));
  CHECK(ctx->limits().maxWorkGroupCount[0] == 7);
}

TEST_CASE("the validation layer reports misuse to the test harness", "[engine][context][validation]") {
  Context& ctx = dm::test::gpu();
  std::vector<std::string> seen;
  ctx.setValidationSink([&](MessageSeverity s, const std::string& text) {
    if (s == MessageSeverity::Error) seen.push_back(text);
  });
  const std::uint32_t before = ctx.validationErrors();
  // A zero-sized buffer is invalid usage (VUID-VkBufferCreateInfo-size-00912).
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = 0;
  ci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer b = VK_NULL_HANDLE;
  if (vkCreateBuffer(ctx.device(), &ci, nullptr, &b) == VK_SUCCESS && b) vkDestroyBuffer(ctx.device(), b, nullptr);
  dm::test::installFailingSink(ctx);
  CHECK(ctx.validationErrors() == before + seen.size());
  REQUIRE(!seen.empty());
  CHECK_THAT(seen.front(), ContainsSubstring("size"));
}

TEST_CASE("the pipeline cache is saved and reused across contexts", "[engine][pipeline]") {
  dm::test::gpu();
  const auto dir = std::filesystem::temp_directory_path() / ("defectmap-cache-test-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  ContextOptions o;
  o.cacheDir = dir.string();
  std::string path;
  {
    auto ctx = dm::test::makeContext(o);
    CHECK(ctx->pipelineCacheBytesLoaded() == 0);
    AreaIntegrate kernel(*ctx);  // builds a pipeline into the cache
    path = ctx->pipelineCachePath();
  }
  REQUIRE(std::filesystem::exists(path));
  // At least the 32-byte header; lavapipe keeps no pipeline binaries in it, real GPU drivers add them.
  CHECK(std::filesystem::file_size(path) >= 32);
  {
    auto ctx = dm::test::makeContext(o);
    CHECK(ctx->pipelineCachePath() == path);
    CHECK(ctx->pipelineCacheBytesLoaded() == std::filesystem::file_size(path));
    AreaIntegrate kernel(*ctx);
  }
  // A cache from another device or driver (corrupt header) is ignored, not fatal.
  {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << "not a pipeline cache at all, but long enough..";
    auto ctx = dm::test::makeContext(o);
    CHECK(ctx->pipelineCacheBytesLoaded() == 0);
  }
  std::filesystem::remove_all(dir);
}
