// `defectmap selftest`: a smoke run of the kernels on the chosen device against their references, on a
// generated image with holes (NaN), several classes and labels. Exit 1 when any result disagrees.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "commands.h"
#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/area_integrate.h"
#include "engine/kernels/copy.h"
#include "kernels-ref/area_integrate.h"

namespace dm::cli {

Handler addSelftest(CLI::App& app) {
  auto* cmd = app.add_subcommand("selftest", "Run every GPU kernel against its CPU reference on generated inputs");
  auto device = std::make_shared<std::string>();
  cmd->add_option("--device", *device, "device spec: auto, gpu, lavapipe, or an index");
  return [device] {
    engine::ContextOptions opt;
    opt.device = *device;
    engine::Context ctx(opt);
    std::printf("device: %s\n", ctx.choiceReason().c_str());

    const std::uint32_t w = 1023, h = 769;
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> area(0.01f, 0.5f);
    std::vector<float> map(w * h);
    std::vector<std::uint16_t> raster(w * h);
    std::vector<std::int32_t> labels(w * h);
    for (std::size_t i = 0; i < map.size(); ++i) {
      map[i] = (rng() % 97 == 0) ? NAN : area(rng);
      raster[i] = static_cast<std::uint16_t>(rng() % 5 == 0 ? (1u << (rng() % 9)) : 0u);
      labels[i] = static_cast<std::int32_t>(rng() % 4);
    }
    const iface::AreaImage image{w, h, map, raster, labels};
    engine::AreaIntegrate gpu(ctx);
    int failures = 0;
    for (const iface::AreaQuery q :
         {iface::AreaQuery{0x1ff}, iface::AreaQuery{0x001}, iface::AreaQuery{0x104, true, 2}}) {
      const auto r = ref::areaIntegrate(image, q);
      const auto g = gpu.run(image, q);
      double absSum = 0;
      for (std::size_t i = 0; i < map.size(); ++i)
        if ((raster[i] & q.classMask) && (!q.useLabel || labels[i] == q.label) && std::isfinite(map[i]))
          absSum += map[i];
      const bool ok = g.count == r.count && g.validCount == r.validCount && g.minX == r.minX && g.maxX == r.maxX &&
                      g.minY == r.minY && g.maxY == r.maxY && std::abs(g.sum - r.sum) <= gpu.sumTolerance() * absSum;
      std::printf("area_integrate %ux%u class 0x%03x%s: gpu %.6f mm2 / ref %.6f mm2, %llu px  %s\n", w, h, q.classMask,
                  q.useLabel ? " label 2" : "", g.sum, r.sum, static_cast<unsigned long long>(g.count),
                  ok ? "ok" : "MISMATCH");
      failures += !ok;
    }
    engine::CopyKernel copy(ctx);
    const std::size_t n = 1 << 20;
    std::vector<float> src(n), back(n);
    for (std::size_t i = 0; i < n; ++i) src[i] = static_cast<float>(i) * 0.5f;
    engine::Buffer a = engine::deviceBufferFrom<float>(ctx, src, "selftest-src");
    engine::Buffer b(ctx, n * sizeof(float), engine::MemoryKind::Device, "selftest-dst");
    copy.run(a, b, n * sizeof(float));
    engine::download(ctx, b, back.data(), n * sizeof(float));
    const bool copyOk = back == src;
    std::printf("copy %zu floats: %s\n", n, copyOk ? "ok" : "MISMATCH");
    failures += !copyOk;
    std::printf("selftest: %s\n", failures ? "FAILED" : "all kernels agree with their references");
    return failures ? 1 : 0;
  };
}

}  // namespace dm::cli
