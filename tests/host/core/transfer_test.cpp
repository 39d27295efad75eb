#include "core/transfer.h"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>
#include <stdexcept>
#include <string>

using namespace dm;
using Catch::Approx;

TEST_CASE("transfer curves: sRGB's published points, power laws, round trips and names", "[core][transfer]") {
  const auto srgb = TransferCurve::parse("srgb");
  // IEC 61966-2-1: the linear toe below 0.0031308 and the value of mid grey.
  CHECK(srgb.encode(0.002) == Approx(0.02584).epsilon(1e-4));
  CHECK(srgb.encode(0.5) == Approx(0.735357).epsilon(1e-5));
  CHECK(srgb.decode(0.5) == Approx(0.214041).epsilon(1e-5));
  const auto g18 = TransferCurve::parse("gamma:1.8");
  CHECK(g18.kind == TransferCurve::Gamma);
  CHECK(g18.decode(0.5) == Approx(0.287175).epsilon(1e-5));
  const auto lin = TransferCurve::parse("linear");
  for (const auto& t : {srgb, g18, lin, TransferCurve::parse("gamma:2.4")}) {
    for (double x : {0.0, 1e-4, 0.01, 0.2, 0.5, 0.93, 1.0}) CHECK(t.decode(t.encode(x)) == Approx(x).margin(1e-12));
    const auto table = t.decodeTable();
    CHECK(table[0] == 0.0f);
    CHECK(table[255] == Approx(1.0f));
    for (int v = 1; v < 256; ++v) CHECK(table[v] > table[v - 1]);
    CHECK(TransferCurve::parse(t.name()).kind == t.kind);
    // Out-of-range input is clamped, never extrapolated into negative light.
    CHECK(t.decode(-0.1) == 0.0);
    CHECK(t.encode(1.5) == Approx(1.0));
  }
  CHECK(TransferCurve::parse(g18.name()).gamma == Approx(1.8));
  for (const std::string bad : {"sRGB ", "gamma", "gamma:", "gamma:0.5", "gamma:5", "gamma:2.2x", "log", ""}) {
    try {
      TransferCurve::parse(bad);
      FAIL("accepted '" << bad << "'");
    } catch (const std::invalid_argument& e) {
      CHECK(std::string(e.what()).find("expected linear, srgb or gamma:G") != std::string::npos);
    }
  }
}
