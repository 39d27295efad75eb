// eval's split of a crack's width error into the deficit measured and the contrast used (eval/width_split.h), on
// drawn cracks whose deficit and contrast are known by hand.
#include "eval/width_split.h"

#include <catch2/catch_approx.hpp>
#include <catch2/catch_test_macros.hpp>

using namespace dm;
using Catch::Approx;

namespace {

synth::Defect crack(std::vector<double> widths, std::vector<double> reflectance) {
  synth::Defect d;
  d.cls = 0;
  for (std::size_t i = 0; i < widths.size(); ++i) d.points.emplace_back(10.0 * i, 0.0);
  d.widths = std::move(widths);
  d.reflectance = std::move(reflectance);
  synth::measure(d);
  return d;
}

}  // namespace

TEST_CASE("a crack's width error splits into its deficit's and its contrast's, their product the whole", "[eval][width_split]") {
  SECTION("uniform crack: a contrast too low makes the width too wide by the contrasts' ratio, the deficit right") {
    const auto t = crack({0.5, 0.5, 0.5}, {0.2, 0.2, 0.2});  // C = 0.8
    // The estimator took C = 0.5 (reflectance 0.5) and measured the right deficit 0.4 mm: width 0.8 mm.
    const auto s = eval::splitWidth(t, 0.8, 0.5);
    REQUIRE(s);
    CHECK(s->contrastTruth == Approx(0.8));
    CHECK(s->contrastUsed == Approx(0.5));
    CHECK(s->contrastRatio == Approx(1.6));
    CHECK(s->deficitRatio == Approx(1.0));
  }
  SECTION("a varying crack's contrast is weighed by its width: the wide dark half holds most of the deficit") {
    // Segments 0-10 mm (widths 1 -> 1, C 0.9) and 10-20 mm (widths 1 -> 0.2, C 0.9 -> 0.3).
    const auto t = crack({1.0, 1.0, 0.2}, {0.1, 0.1, 0.7});
    const double area = 10 * 1.0 + 10 * 0.6, deficit = 10 * 0.9 + 10 * 0.5 * (0.9 + 0.2 * 0.3);
    const double w = 0.7, r = 0.4;
    const auto s = eval::splitWidth(t, w, r);
    REQUIRE(s);
    CHECK(t.meanWidth == Approx(area / 20));
    CHECK(s->contrastTruth == Approx(deficit / area));
    CHECK(s->deficitRatio * s->contrastRatio == Approx(w / t.meanWidth));
    CHECK(s->deficitRatio == Approx(w * (1 - r) / (deficit / 20)));
  }
  SECTION("no split without the truth's reflectance, or with a contrast that is not positive") {
    CHECK_FALSE(eval::splitWidth(crack({0.5, 0.5}, {}), 0.5, 0.3));
    CHECK_FALSE(eval::splitWidth(crack({0.5, 0.5}, {0.2, 0.2}), 0.5, 1.0));
    CHECK_FALSE(eval::splitWidth(crack({0.5, 0.5}, {1.0, 1.0}), 0.5, 0.3));
  }
}
