#include "engine/device_choice.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>

#include "engine/error.h"

using namespace dm::engine;
using Catch::Matchers::ContainsSubstring;

namespace {
const std::vector<DeviceCandidate> kMixed = {
    {"llvmpipe", DeviceKind::Cpu, true, ""},
    {"Intel UHD", DeviceKind::Integrated, true, ""},
    {"NVIDIA H100", DeviceKind::Discrete, true, ""},
    {"old GPU", DeviceKind::Discrete, false, "Vulkan 1.0.0 < 1.1"},
};
}

TEST_CASE("auto prefers discrete over integrated over CPU, skipping unusable devices", "[engine][device]") {
  CHECK(chooseDevice(kMixed, "auto").index == 2);
  CHECK(chooseDevice(kMixed, "").index == 2);
  CHECK(chooseDevice({kMixed[0], kMixed[1]}, "auto").index == 1);
  CHECK(chooseDevice({kMixed[0]}, "auto").index == 0);
  CHECK_THAT(chooseDevice(kMixed, "auto").reason, ContainsSubstring("NVIDIA H100"));
  // Equal rank: the lowest index wins.
  CHECK(chooseDevice({kMixed[3], kMixed[2], kMixed[2]}, "auto").index == 1);
}

TEST_CASE("gpu and lavapipe pick by type and fail clearly when absent", "[engine][device]") {
  CHECK(chooseDevice(kMixed, "gpu").index == 2);
  CHECK(chooseDevice(kMixed, "lavapipe").index == 0);
  CHECK_THROWS_WITH(chooseDevice({kMixed[0]}, "gpu"), ContainsSubstring("no usable discrete or integrated GPU"));
  CHECK_THROWS_WITH(chooseDevice({kMixed[2]}, "lavapipe"), ContainsSubstring("mesa-vulkan-drivers"));
  CHECK_THROWS_WITH(chooseDevice({}, "auto"), ContainsSubstring("no Vulkan devices found"));
}

TEST_CASE("a device index is taken literally, and checked", "[engine][device]") {
  CHECK(chooseDevice(kMixed, "1").index == 1);
  CHECK_THROWS_WITH(chooseDevice(kMixed, "3"), ContainsSubstring("unusable"));
  CHECK_THROWS_WITH(chooseDevice(kMixed, "9"), ContainsSubstring("out of range"));
  CHECK_THROWS_WITH(chooseDevice(kMixed, "fast"), ContainsSubstring("expected auto, gpu, lavapipe or a device index"));
  CHECK_THROWS_WITH(chooseDevice(kMixed, "1x"), ContainsSubstring("expected auto"));
}
