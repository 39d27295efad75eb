#include "gpu.h"

#include <catch2/catch_test_macros.hpp>
#include <cstdlib>
#include <cstring>
#include <string>

namespace dm::test {

namespace {

std::unique_ptr<engine::Context> g_ctx;
std::unique_ptr<Backend> g_backend;  // on g_ctx
std::string g_error;  // why there is no device, once known
bool g_tried = false;
unsigned g_teardownErrors = 0;
bool g_inTeardown = false;

bool requireGpu() {
  const char* v = std::getenv("DEFECTMAP_REQUIRE_GPU");
  return v && *v && std::strcmp(v, "0") != 0;
}

}  // namespace

void installFailingSink(engine::Context& ctx) {
  ctx.setValidationSink([](engine::MessageSeverity s, const std::string& text) {
    if (s != engine::MessageSeverity::Error) return;
    if (g_inTeardown) {
      ++g_teardownErrors;
      return;
    }
    FAIL_CHECK("Vulkan validation error: " << text);
  });
}

namespace {

engine::ContextOptions withTestDefaults(engine::ContextOptions o) {
  o.validation = true;
#ifdef DEFECTMAP_TEST_CACHE_DIR
  if (!o.cacheDir) o.cacheDir = std::string(DEFECTMAP_TEST_CACHE_DIR);
#endif
  return o;
}

void noDevice(const std::string& why) {
  if (requireGpu()) FAIL("no Vulkan device and DEFECTMAP_REQUIRE_GPU=1: " << why);
  SKIP("no Vulkan device: " << why);
}

}  // namespace

engine::Context& gpu() {
  if (!g_tried) {
    g_tried = true;
    try {
      g_ctx = std::make_unique<engine::Context>(withTestDefaults({}));
      installFailingSink(*g_ctx);
    } catch (const std::exception& e) {
      g_error = e.what();
    }
  }
  if (!g_ctx) noDevice(g_error);
  return *g_ctx;
}

std::unique_ptr<engine::Context> makeContext(engine::ContextOptions options) {
  gpu();  // skips or fails the same way when there is no device
  auto ctx = std::make_unique<engine::Context>(withTestDefaults(std::move(options)));
  installFailingSink(*ctx);
  return ctx;
}

Backend& gpuBackend() {
  engine::Context& ctx = gpu();
  if (!g_backend) g_backend = Backend::onDevice(ctx);
  return *g_backend;
}

Backend& refBackend() {
  static std::unique_ptr<Backend> b = Backend::reference();
  return *b;
}

unsigned shutdownGpu() {
  g_inTeardown = true;
  g_backend.reset();  // its kernels live on the context
  g_ctx.reset();
  return g_teardownErrors;
}

}  // namespace dm::test
