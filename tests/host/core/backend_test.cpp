// The run backend: the device and the reference give the same kernels' results, and a validation error the
// device reports fails the stage it happened in (a run does not finish on a misused API).
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>

#include "core/backend.h"
#include "engine/context.h"
#include "support/gpu.h"

using namespace dm;

TEST_CASE("backend: a validation error fails the stage it happened in", "[core][backend]") {
  test::gpu();  // skips (or fails with DEFECTMAP_REQUIRE_GPU) without a device
  auto backend = Backend::open("lavapipe");
  REQUIRE(backend->onGpu());
  REQUIRE_NOTHROW(backend->requireNoValidationErrors("the frames stage"));
  // What the Khronos layer's messenger calls; the backend cannot tell it from the real thing.
  backend->context()->onMessage(engine::MessageSeverity::Error, "VUID-test: a misused descriptor");
  CHECK_THROWS_WITH(backend->requireNoValidationErrors("the vote stage"),
                    Catch::Matchers::ContainsSubstring("the vote stage") &&
                        Catch::Matchers::ContainsSubstring("VUID-test: a misused descriptor"));
  CHECK_NOTHROW(Backend::reference()->requireNoValidationErrors("the vote stage"));
}

TEST_CASE("backend: area_integrate on the device and on the reference", "[core][backend]") {
  Backend& gpu = test::gpuBackend();
  Backend& ref = test::refBackend();
  const std::uint32_t w = 37, h = 23;
  std::vector<float> map(w * h);
  std::vector<std::uint16_t> raster(w * h);
  for (std::size_t i = 0; i < map.size(); ++i) {
    map[i] = i % 11 == 0 ? NAN : 0.25f + 0.01f * static_cast<float>(i % 7);
    raster[i] = static_cast<std::uint16_t>(i % 3 == 0 ? 1 : 0);
  }
  const iface::AreaImage img{w, h, map, raster, {}};
  const auto a = gpu.integrate(img, {1}), b = ref.integrate(img, {1});
  CHECK(a.count == b.count);
  CHECK(a.validCount == b.validCount);
  CHECK(std::abs(a.sum - b.sum) <= 1e-5 * b.sum);
  CHECK(ref.maxBindingBytes() == UINT64_MAX);
  CHECK(gpu.maxBindingBytes() > 0);
}

TEST_CASE("backend: an unknown device names every choice, ref included", "[core][backend]") {
  for (const char* spec : {"banana", "1x", "-1", "1234"})
    CHECK_THROWS_WITH(Backend::open(spec), Catch::Matchers::Equals(std::string("device '") + spec +
                                                                  "': expected auto, gpu, lavapipe, ref or a device index"));
  CHECK(Backend::open("ref")->context() == nullptr);
  // Empty: DEFECTMAP_DEVICE, else auto; a bad spec from the environment says where it came from.
  ::setenv("DEFECTMAP_DEVICE", "ref", 1);
  CHECK(Backend::resolveSpec("") == "ref");
  CHECK(Backend::open("")->context() == nullptr);
  ::setenv("DEFECTMAP_DEVICE", "banana", 1);
  CHECK_THROWS_WITH(Backend::open(""), Catch::Matchers::ContainsSubstring("device 'banana' (from DEFECTMAP_DEVICE)"));
  ::unsetenv("DEFECTMAP_DEVICE");
  CHECK(Backend::resolveSpec("") == "auto");
  CHECK(Backend::resolveSpec("lavapipe") == "lavapipe");
}
