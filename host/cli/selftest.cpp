// `defectmap selftest`: a smoke run of every kernel on the chosen device against its reference twin, on
// generated inputs (holes, several classes, a tilted wall, random masks). Exit 1 when any result disagrees.
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "commands.h"
#include "core/backend.h"
#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/area_integrate.h"
#include "engine/kernels/copy.h"
#include "kernels-ref/area_integrate.h"
#include "scale/align.h"
#include "synth/sensor.h"
#include "vote/vote.h"

namespace dm::cli {

Handler addSelftest(CLI::App& app) {
  auto* cmd = app.add_subcommand("selftest", "Run every GPU kernel against its CPU reference on generated inputs");
  // (area_integrate, copy, depth_warp + scale_map, project_vote; tolerances as in each kernel's header)
  cmd->footer("Example:\n  defectmap selftest --device lavapipe");
  auto device = std::make_shared<std::string>();
  addDeviceOption(cmd, *device);
  return [device] {
    const std::string spec = Backend::resolveSpec(*device);
    if (spec == "ref") {
      // The reference kernels are what the GPU kernels are held to; there is nothing to hold them to here.
      std::printf("device: reference kernels (no Vulkan)\n");
      std::printf("selftest: nothing to compare: --device ref runs the reference kernels, the yardstick the GPU "
                  "kernels are checked against\n");
      return 0;
    }
    if (!Backend::validSpec(spec))
      throw std::invalid_argument("DEFECTMAP_DEVICE '" + spec + "': expected auto, gpu, lavapipe, ref or a device index");
    engine::ContextOptions opt;
    opt.device = spec;
    engine::Context ctx(opt);
    std::printf("device: %s\n", ctx.choiceReason().c_str());
    const auto gpuBackend = Backend::onDevice(ctx), refBackend = Backend::reference();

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
      const double absSum = ref::areaAbsSum(image, q);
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
    // depth_warp + scale_map: a tilted wall seen by the Femto Bolt-like rig at 640x360, GPU vs reference.
    {
      const auto sensor = dm::synth::femtoBoltLike(640, 360, 256, 256);
      std::vector<std::uint16_t> depth(256 * 256);
      for (int v = 0; v < 256; ++v)
        for (int u = 0; u < 256; ++u) {
          const auto r = sensor.depth.unproject(Eigen::Vector2d(u, v));
          const double z = r ? 650.0 / (1.0 + 0.3 * r->x()) : 0;
          depth[static_cast<std::size_t>(v) * 256 + u] =
              static_cast<std::uint16_t>(z > 0 && z < 3000 ? std::lround(z) : 0);
        }
      scale::Aligner onGpu(*gpuBackend, sensor.depth, sensor.rgb, sensor.depthToRgb, 1.0),
          onRef(*refBackend, sensor.depth, sensor.rgb, sensor.depthToRgb, 1.0);
      const auto g = onGpu.align(depth), r = onRef.align(depth);
      std::size_t bad = 0, valid = 0;
      for (std::size_t i = 0; i < g.depth.size(); ++i) {
        valid += r.depth[i] > 0;
        // Winners can differ only where a projection is within rounding of a pixel boundary (iface/depth_warp.h).
        bad += std::abs(g.depth[i] - r.depth[i]) > 1e-3f * std::max(1.0f, r.depth[i]) ||
               (!std::isnan(r.area[i]) && std::abs(g.area[i] - r.area[i]) > 1e-3f * r.area[i]);
      }
      const bool ok = valid > g.depth.size() / 2 && bad <= g.depth.size() / 1000;
      std::printf("depth_warp + scale_map 256x256 -> 640x360: %zu valid pixels, %zu differ  %s\n", valid, bad,
                  ok ? "ok" : "MISMATCH");
      failures += !ok;
    }
    // project_vote: 20001 points on that wall in 5 views with random masks, GPU vs reference.
    {
      const auto cam = dm::synth::femtoBoltLike(320, 180, 64, 64).rgb;
      std::vector<iface::vec4> pts;
      for (int i = 0; i < 20001; ++i)
        pts.push_back({static_cast<float>(rng() % 1200), static_cast<float>(rng() % 700), 0, 1});
      std::vector<std::vector<std::uint16_t>> masks(5);
      std::vector<vote::View> views;
      for (int k = 0; k < 5; ++k) {
        masks[k].resize(320 * 180);
        for (auto& m : masks[k]) m = static_cast<std::uint16_t>(rng() % 7 == 0 ? 1u << (rng() % 9) : 0u);
        vote::View v;
        v.camera = cam;
        v.pose =
            geom::lookAt(Eigen::Vector3d(300 + 150 * k, 350, 600), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 1, 0));
        v.globalIndex = static_cast<std::uint32_t>(k);
        v.maskWidth = 320;
        v.maskHeight = 180;
        v.mask = masks[k];
        views.push_back(v);
      }
      const auto g = vote::countVotes(*gpuBackend, pts, {}, {}, views, {}),
                 r = vote::countVotes(*refBackend, pts, {}, {}, views, {});
      std::size_t bad = 0, seen = 0;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        seen += r[i].observations > 0;
        bad += g[i].observations != r[i].observations || g[i].perClass != r[i].perClass;
      }
      const bool ok = seen > pts.size() / 2 && bad <= pts.size() / 500;  // boundary-rounding cases only
      std::printf("project_vote %zu points x %zu views: %zu observed, %zu differ  %s\n", pts.size(), views.size(), seen,
                  bad, ok ? "ok" : "MISMATCH");
      failures += !ok;
    }
    std::printf("selftest: %s\n", failures ? "FAILED" : "all kernels agree with their references");
    return failures ? 1 : 0;
  };
}

}  // namespace dm::cli
