// area_integrate: GPU wrapper against the reference twin on seeded, awkward inputs.
// Tolerance (see engine/kernels/area_integrate.h): counts and bounding boxes exact; the sum within
// (ITEMS * QUAD + local size) * 2^-24 * Σ|value| — each float addition inside a work group rounds once,
// and the work groups' partials are added in double on the host.
#include "engine/kernels/area_integrate.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/generators/catch_generators.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <limits>

#include "engine/context.h"
#include "kernels-ref/area_integrate.h"
#include "support/gpu.h"
#include "support/random_image.h"

using namespace dm;
using Catch::Matchers::ContainsSubstring;
using iface::AreaImage;
using iface::AreaQuery;
using iface::AreaResult;

namespace {

void checkAgainstRef(engine::AreaIntegrate& gpu, const test::RandomAreaImage& im, const AreaQuery& q) {
  const AreaImage view{im.width, im.height, im.map, im.raster, im.labels};
  const AreaResult r = ref::areaIntegrate(view, q);
  const AreaResult g = gpu.run(view, q);
  INFO("image " << im.width << "x" << im.height << " class mask 0x" << std::hex << q.classMask << std::dec << " label "
                << (q.useLabel ? std::to_string(q.label) : "none"));
  CHECK(g.count == r.count);
  CHECK(g.validCount == r.validCount);
  CHECK(g.minX == r.minX);
  CHECK(g.minY == r.minY);
  CHECK(g.maxX == r.maxX);
  CHECK(g.maxY == r.maxY);
  CHECK(std::isfinite(g.sum));
  CHECK(std::abs(g.sum - r.sum) <= gpu.sumTolerance() * ref::areaAbsSum(view, q));
}

}  // namespace

TEST_CASE("area_integrate matches the reference on odd sizes, holes and every class bit", "[kernels][area]") {
  engine::Context& ctx = test::gpu();
  engine::AreaIntegrate gpu(ctx);
  // Widths under a quad (1-3) and not a multiple of it (5, 13, 1023), so quads run over rows' ends.
  const auto [w, h] = GENERATE(std::pair<unsigned, unsigned>{1, 1}, std::pair<unsigned, unsigned>{2, 9},
                               std::pair<unsigned, unsigned>{3, 11}, std::pair<unsigned, unsigned>{5, 3},
                               std::pair<unsigned, unsigned>{13, 7},
                               std::pair<unsigned, unsigned>{1023, 769}, std::pair<unsigned, unsigned>{4096, 2160});
  const auto im = test::randomAreaImage(w, h, 1000 + w, 0.03, 0.3, 5);
  for (unsigned c = 0; c < 9; ++c) checkAgainstRef(gpu, im, {static_cast<std::uint16_t>(1u << c)});
  checkAgainstRef(gpu, im, {0x1ff});
  checkAgainstRef(gpu, im, {0x1ff, true, 3});
  checkAgainstRef(gpu, im, {0x006, true, 0});
}

TEST_CASE("area_integrate on empty and full masks", "[kernels][area]") {
  engine::Context& ctx = test::gpu();
  engine::AreaIntegrate gpu(ctx);
  auto im = test::randomAreaImage(641, 479, 5, 0.0, 0.0, 1);
  const AreaResult empty = gpu.run({im.width, im.height, im.map, im.raster, im.labels}, {0x1ff});
  CHECK(empty.empty());
  CHECK(empty.sum == 0.0);
  CHECK(empty.maxX == -1);
  std::fill(im.raster.begin(), im.raster.end(), std::uint16_t{0x1ff});
  checkAgainstRef(gpu, im, {0x1ff});
  const AreaResult full = gpu.run({im.width, im.height, im.map, im.raster, {}}, {0x100});
  CHECK(full.count == 641u * 479u);
  CHECK((full.minX == 0 && full.minY == 0 && full.maxX == 640 && full.maxY == 478));
  // Bits outside the 9 classes are ignored by a 9-class mask, and a mask with no class matches nothing.
  std::fill(im.raster.begin(), im.raster.end(), std::uint16_t{0xfe00});
  CHECK(gpu.run({im.width, im.height, im.map, im.raster, {}}, {0x1ff}).empty());
  CHECK(gpu.run({im.width, im.height, im.map, im.raster, {}}, {0}).empty());
}

TEST_CASE("area_integrate leaves NaN and inf out of the sum but counts the pixels", "[kernels][area]") {
  engine::Context& ctx = test::gpu();
  engine::AreaIntegrate gpu(ctx);
  auto im = test::randomAreaImage(97, 31, 9, 0.5, 1.0, 2);
  checkAgainstRef(gpu, im, {0x1ff});
  std::fill(im.map.begin(), im.map.end(), std::numeric_limits<float>::quiet_NaN());
  const AreaResult r = gpu.run({im.width, im.height, im.map, im.raster, {}}, {0x1ff});
  CHECK(r.count == 97u * 31u);
  CHECK(r.validCount == 0);
  CHECK(r.sum == 0.0);
}

TEST_CASE("area_integrate chunks an image over a small binding range and a narrow grid", "[kernels][area]") {
  engine::ContextOptions o;
  o.maxBindingBytes = 64 << 10;  // 16 K floats per chunk
  o.maxGroupsX = 3;              // forces 2D work-group grids
  auto ctx = test::makeContext(o);
  engine::AreaIntegrate gpu(*ctx);
  const auto im = test::randomAreaImage(1021, 257, 77, 0.02, 0.5, 3);
  checkAgainstRef(gpu, im, {0x1ff});
  checkAgainstRef(gpu, im, {0x010, true, 1});
}

TEST_CASE("area_integrate rejects inputs whose sizes disagree", "[kernels][area]") {
  engine::Context& ctx = test::gpu();
  engine::AreaIntegrate gpu(ctx);
  auto im = test::randomAreaImage(10, 10, 1, 0, 0.5, 2);
  im.raster.pop_back();
  CHECK_THROWS_WITH(gpu.run({10, 10, im.map, im.raster, {}}, {}),
                    ContainsSubstring("the class raster has 99 values, expected width*height = 10*10 = 100"));
  CHECK_THROWS_WITH(ref::areaIntegrate({10, 10, im.map, im.raster, {}}, {}), ContainsSubstring("class raster"));
}
