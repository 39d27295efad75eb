// Uses defectmap::engine alone: the reference area_integrate on a small image against its sum by hand, the
// engine's device list, and the installed SPIR-V.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "engine/context.h"
#include "engine/error.h"
#include "kernels-ref/area_integrate.h"

int main() {
  const std::uint32_t w = 5, h = 3;
  std::vector<float> map(w * h);
  std::vector<std::uint16_t> raster(w * h);
  double expected = 0;
  for (std::uint32_t i = 0; i < w * h; ++i) {
    map[i] = 0.25f * static_cast<float>(i + 1);
    raster[i] = (i % 3 == 0) ? 1 : 4;  // crack on every third pixel
    if (i % 3 == 0) expected += map[i];
  }
  const dm::iface::AreaImage image{w, h, map, raster, {}};
  const auto r = dm::ref::areaIntegrate(image, dm::iface::AreaQuery{0x1});
  std::printf("kernels_only: area %.3f mm2 over %llu px (expected %.3f)\n", r.sum,
              static_cast<unsigned long long>(r.count), expected);
  if (std::abs(r.sum - expected) > 1e-9 || r.count != 5) return 1;
  try {
    std::printf("kernels_only: %zu Vulkan devices\n", dm::engine::Context::enumerate().size());
  } catch (const dm::engine::EngineError& e) {
    std::printf("kernels_only: no Vulkan: %s\n", e.what());
  }
  const auto spv = std::filesystem::path(SPIRV_DIR) / "area_integrate.spv";
  if (!std::filesystem::exists(spv) || std::filesystem::file_size(spv) < 100) {
    std::fprintf(stderr, "kernels_only: %s missing\n", spv.c_str());
    return 1;
  }
  std::printf("kernels_only: %s, %ju bytes\n", spv.c_str(), static_cast<std::uintmax_t>(std::filesystem::file_size(spv)));
  return 0;
}
