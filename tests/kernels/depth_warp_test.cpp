// depth_warp and scale_map, GPU wrapper against the reference twins on seeded, awkward inputs.
// Tolerances: projection is float arithmetic with a division (2.5 ulp on GPUs) and a distortion polynomial,
// so vertex positions agree within 1e-5 of their magnitude (+1e-4 px) and depths within 1e-5 relative.
// Raster and resolve decide in integers on the snapped vertices: fed the same vertices, the winners are
// identical and the interpolated depths within 1e-5 relative. scale_map: sx, sy within 1e-6 relative (one
// division), the area within 1e-4 relative (float differences of nearly equal points vs double).
#include "engine/kernels/depth_warp.h"

#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <random>
#include <tuple>

#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/scale_map.h"
#include "geom/camera.h"
#include "kernels-ref/depth_warp.h"
#include "kernels-ref/scale_map.h"
#include "scale/align.h"
#include "support/gpu.h"

using namespace dm;
using iface::vec2;
using iface::vec4;

namespace {

struct Case {
  geom::Camera depth, rgb;
  geom::Pose T;
  std::vector<std::uint16_t> image;
};

// A random rig and a depth image of a tilted plane with a box in front (discontinuities), holes, and values
// at the sensor's limits (1 unit and 65535 units).
Case randomCase(std::uint32_t seed, int dw, int dh, int rw, int rh) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Case c;
  c.depth = geom::Camera::fromFov(dw, dh, 100, 90);
  c.depth.dist = {0.03 * u(rng), 0.01 * u(rng), 0, 0, 0, 0, 0, 0};
  c.rgb = geom::Camera::fromFov(rw, rh, 75, 50);
  c.rgb.dist = {0.08 * u(rng), -0.05 * u(rng), 0.001 * u(rng), 0.001 * u(rng), 0.01 * u(rng), 0, 0, 0};
  c.T.R = (Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d::UnitX()) *
           Eigen::AngleAxisd(0.1 * u(rng), Eigen::Vector3d::UnitY()))
              .toRotationMatrix();
  c.T.t = Eigen::Vector3d(-32 + 5 * u(rng), 2 * u(rng), 2 * u(rng));
  c.image.resize(static_cast<std::size_t>(dw) * dh);
  for (int y = 0; y < dh; ++y)
    for (int x = 0; x < dw; ++x) {
      double z = 600 + 300 * (x - dw / 2.0) / dw + 150 * (y - dh / 2.0) / dh;  // tilted plane, mm
      if (x > dw / 3 && x < dw / 2 && y > dh / 3 && y < 2 * dh / 3) z -= 250;  // a box in front
      std::uint16_t d = static_cast<std::uint16_t>(std::lround(z * 10));       // 0.1 mm units
      const std::uint32_t r = rng() % 100;
      if (r < 3)
        d = 0;
      else if (r == 3)
        d = 1;
      else if (r == 4)
        d = 65535;
      c.image[static_cast<std::size_t>(y) * dw + x] = d;
    }
  return c;
}

}  // namespace

// Both rasters: the one pass on 64-bit atomics (where the device has them) and the two 32-bit passes.
TEST_CASE("depth_warp matches its reference: projection within tolerance, winners identical", "[kernels][depth_warp]") {
  engine::ContextOptions twoPass;
  twoPass.noInt64Atomics = true;
  const auto twoPassCtx = test::makeContext(twoPass);
  for (engine::Context* ctxp : {&test::gpu(), twoPassCtx.get()})
    for (auto [seed, dw, dh, rw, rh] : {std::tuple{1u, 37, 29, 101, 77}, std::tuple{2u, 64, 48, 320, 181},
                                        std::tuple{3u, 2, 2, 7, 5}, std::tuple{4u, 129, 97, 640, 361}}) {
      engine::Context& ctx = *ctxp;
      engine::DepthWarp gpu(ctx);
      const Case c = randomCase(seed, dw, dh, rw, rh);
      const auto pp = scale::projectParams(c.depth, c.rgb, c.T, 0.1);
      const auto rays = scale::rayMap(c.depth);
      engine::Buffer raysGpu = engine::deviceBufferFrom<vec2>(ctx, rays, "rays");
      gpu.run(c.image, raysGpu, pp, 20, 0.03f);
      std::vector<vec4> gv(rays.size());
      engine::download(ctx, gpu.vertices(), gv.data(), gv.size() * sizeof(vec4));
      const auto rv = ref::depthProject(pp, c.image, rays);
      INFO("seed " << seed << " depth " << dw << "x" << dh << " -> " << rw << "x" << rh << ", raster in "
                   << (gpu.lastOnePass() ? "one 64-bit pass" : "two passes"));
      CHECK(gpu.lastOnePass() == (ctxp == &test::gpu() && ctx.limits().bufferInt64Atomics &&
                                  std::uint64_t(rw) * rh * 8 <= ctx.limits().maxStorageBufferRange));
      int validMismatch = 0;
      for (std::size_t i = 0; i < rv.size(); ++i) {
        if ((gv[i].w != 0) != (rv[i].w != 0)) {
          ++validMismatch;
          continue;
        }
        if (rv[i].w == 0) continue;
        CHECK(std::abs(gv[i].x - rv[i].x) <= 1e-5f * std::abs(rv[i].x) + 1e-4f);
        CHECK(std::abs(gv[i].y - rv[i].y) <= 1e-5f * std::abs(rv[i].y) + 1e-4f);
        CHECK(std::abs(gv[i].z - rv[i].z) <= 1e-5f * rv[i].z);
      }
      CHECK(validMismatch == 0);
      // Raster + resolve on the GPU's own vertices: exact winners.
      const iface::DepthRasterParams rp{pp.depth_width, pp.depth_height, pp.out_width, pp.out_height, 20, 0.03f, 0, 0};
      const auto rr = ref::depthRaster(rp, gv);
      const std::vector<std::uint32_t> gw = gpu.downloadWinners();
      std::vector<float> gd(rr.depth.size());
      engine::download(ctx, gpu.alignedDepth(), gd.data(), gd.size() * 4);
      CHECK(gw == rr.winner);
      int covered = 0;
      for (std::size_t i = 0; i < gd.size(); ++i) {
        covered += rr.depth[i] > 0;
        CHECK(std::abs(gd[i] - rr.depth[i]) <= 1e-5f * rr.depth[i]);
      }
      if (dw > 2) CHECK(covered > static_cast<int>(gd.size()) / 4);  // the plane fills much of the view
    }
}

TEST_CASE("depth_warp: all-invalid depth, points behind the camera, nothing outside the image",
          "[kernels][depth_warp]") {
  engine::Context& ctx = test::gpu();
  engine::DepthWarp gpu(ctx);
  Case c = randomCase(9, 33, 31, 97, 65);
  const auto rays = scale::rayMap(c.depth);
  engine::Buffer raysGpu = engine::deviceBufferFrom<vec2>(ctx, rays, "rays");
  auto readDepth = [&](std::size_t n) {
    std::vector<float> d(n);
    engine::download(ctx, gpu.alignedDepth(), d.data(), n * 4);
    return d;
  };
  const std::size_t n = 97 * 65;
  std::vector<std::uint16_t> zero(c.image.size(), 0);
  gpu.run(zero, raysGpu, scale::projectParams(c.depth, c.rgb, c.T, 0.1), 20, 0.03f);
  for (float d : readDepth(n)) CHECK(d == 0.0f);
  // The RGB camera turned round: every point is behind it.
  geom::Pose back = c.T;
  back.R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix() * c.T.R;
  gpu.run(c.image, raysGpu, scale::projectParams(c.depth, c.rgb, back, 0.1), 20, 0.03f);
  for (float d : readDepth(n)) CHECK(d == 0.0f);
  // Shifted far sideways: everything projects outside the image.
  geom::Pose aside = c.T;
  aside.t.x() += 5000;
  gpu.run(c.image, raysGpu, scale::projectParams(c.depth, c.rgb, aside, 0.1), 20, 0.03f);
  for (float d : readDepth(n)) CHECK(d == 0.0f);
}

TEST_CASE("scale_map matches its reference", "[kernels][scale_map]") {
  engine::Context& ctx = test::gpu();
  engine::ScaleMap gpu(ctx);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  // Steps that divide the sides and do not, and one wider than the small images: the kernel works on
  // lattices of pixels `step` apart, in blocks, so partial blocks and phases with fewer columns occur. Widths
  // and steps that are multiples of 4 take the quad walk (one a single quad wide, one with a step wider
  // than the image, row counts that leave a partial block).
  for (auto [w, h, distorted, step] :
       {std::tuple{1, 1, 0u, 2u}, std::tuple{13, 7, 0u, 2u}, std::tuple{321, 203, 0u, 1u}, std::tuple{13, 7, 1u, 2u},
        std::tuple{321, 203, 1u, 1u}, std::tuple{13, 7, 0u, 18u}, std::tuple{321, 203, 1u, 5u},
        std::tuple{322, 97, 0u, 18u}, std::tuple{64, 64, 1u, 4u}, std::tuple{320, 203, 0u, 4u},
        std::tuple{324, 97, 1u, 12u}, std::tuple{16, 9, 0u, 20u}, std::tuple{4, 1, 1u, 8u}}) {
    geom::Camera cam = geom::Camera::fromFov(w, h, 70, 50);
    if (distorted) cam.dist = {-0.12, 0.05, 0.001, -0.002, 0, 0, 0, 0};
    auto rays = scale::rayMap(cam);
    if (distorted) rays[rays.size() / 3] = {NAN, NAN};  // a pixel without a ray: its neighbours go one-sided
    std::vector<float> depth(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        float d = 500 + 2.0f * x + 1.0f * y + u(rng);
        if (u(rng) < 0.05f) d = 0;
        if (x > w / 2) d += 300;  // a depth edge
        depth[static_cast<std::size_t>(y) * w + x] = d;
      }
    const iface::ScaleMapParams p{static_cast<std::uint32_t>(w),
                                  static_cast<std::uint32_t>(h),
                                  static_cast<float>(cam.fx),
                                  static_cast<float>(cam.fy),
                                  20,
                                  0.03f,
                                  0,
                                  step,
                                  distorted};
    engine::Buffer d = engine::deviceBufferFrom<float>(ctx, depth, "depth");
    engine::Buffer r = engine::deviceBufferFrom<vec2>(ctx, rays, "rays");
    gpu.run(d, r, p);
    const auto ref = ref::scaleMap(p, depth, rays);
    const std::size_t n = depth.size();
    std::vector<float> sx(n), sy(n), area(n);
    engine::download(ctx, gpu.sx(), sx.data(), n * 4);
    engine::download(ctx, gpu.sy(), sy.data(), n * 4);
    engine::download(ctx, gpu.area(), area.data(), n * 4);
    INFO(w << "x" << h << (distorted ? " distorted" : "") << " step " << step);
    for (std::size_t i = 0; i < n; ++i) {
      CHECK(std::isnan(sx[i]) == std::isnan(ref.sx[i]));
      CHECK(std::isnan(area[i]) == std::isnan(ref.area[i]));
      if (!std::isnan(ref.sx[i])) {
        CHECK(std::abs(sx[i] - ref.sx[i]) <= 1e-6f * ref.sx[i]);
        CHECK(std::abs(sy[i] - ref.sy[i]) <= 1e-6f * ref.sy[i]);
      }
      if (!std::isnan(ref.area[i])) CHECK(std::abs(area[i] - ref.area[i]) <= 1e-4f * ref.area[i]);
    }
  }
}
