// `auto`: a GPU when there is one; with only CPU implementations, lavapipe or the reference kernels by a probe
// measured once and remembered; the reference kernels without Vulkan.
#include "run/device_probe.h"

#include <catch2/catch_test_macros.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <tuple>

#include "engine/context.h"
#include "engine/kernels_fingerprint.h"
#include "support/gpu.h"

using namespace dm;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct CacheDir {
  fs::path dir;
  explicit CacheDir(const std::string& name) : dir(fs::path(DEFECTMAP_TEST_CACHE_DIR) / name) {
    fs::remove_all(dir);
    ::setenv("DEFECTMAP_CACHE_DIR", dir.c_str(), 1);
  }
  ~CacheDir() { ::unsetenv("DEFECTMAP_CACHE_DIR"); }
};

}  // namespace

TEST_CASE("auto: the probe's decision is measured once, remembered and followed", "[core][backend][auto]") {
  (void)test::gpu();  // a Vulkan device (skipped out loud without one)
  const auto devices = engine::Context::enumerate();
  bool onlyCpu = true;
  for (const auto& d : devices) onlyCpu &= !d.usable || d.kind == engine::DeviceKind::Cpu;
  CacheDir cache("auto-probe");
  const run::AutoDecision first = run::decideAuto();
  INFO(first.reason);
  if (!onlyCpu) {  // a GPU: taken without a probe
    CHECK(first.spec != "ref");
    CHECK(!fs::exists(cache.dir / "auto-device.json"));
    return;
  }
  REQUIRE(fs::exists(cache.dir / "auto-device.json"));
  const json file = json::parse(std::ifstream(cache.dir / "auto-device.json"));
  REQUIRE(file["format"] == "defectmap-auto-device");
  REQUIRE(file["entries"].size() == 1);
  const std::string key = file["entries"].begin().key();
  const json j = file["entries"].begin().value();
  CHECK(key.find(devices[0].name) != std::string::npos);
  // A changed kernel is measured again: the key carries the kernels' fingerprint.
  const std::string fingerprint = engine::kernelsFingerprint();
  CHECK(fingerprint.size() == 16);
  CHECK(fingerprint.find_first_not_of("0123456789abcdef") == std::string::npos);
  CHECK(fingerprint == engine::kernelsFingerprint());
  CHECK(key.find("kernels " + fingerprint) != std::string::npos);
  CHECK(j["reference_s"].get<double>() > 0);
  CHECK(j["device_s"].get<double>() > 0);
  CHECK((first.spec == "ref") == (j["reference_s"].get<double>() < j["device_s"].get<double>()));
  CHECK(first.reason.find("measured now") != std::string::npos);
  // The second time it is read back, not measured.
  const run::AutoDecision second = run::decideAuto();
  CHECK(second.spec == first.spec);
  CHECK(second.reason.find("measured 20") != std::string::npos);
  // The recorded figures decide, both ways.
  for (const auto& [ref, dev, expectRef] : {std::tuple{1.0, 2.0, true}, std::tuple{2.0, 1.0, false}}) {
    json k = file;
    k["entries"][key]["reference_s"] = ref;
    k["entries"][key]["device_s"] = dev;
    std::ofstream(cache.dir / "auto-device.json") << k.dump();
    const run::AutoDecision d = run::decideAuto();
    CHECK((d.spec == "ref") == expectRef);
    std::string why;
    const auto backend = run::openBackend("auto", &why);
    CHECK(backend->onGpu() == !expectRef);
    CHECK(why == d.reason);
  }
  // Another machine's record (another key) or a broken file: measured again.
  json other = file;
  other["entries"] = {{"another machine", j}};
  std::ofstream(cache.dir / "auto-device.json") << other.dump();
  CHECK(run::decideAuto().reason.find("measured now") != std::string::npos);
  // ... and kept beside the other machine's.
  CHECK(json::parse(std::ifstream(cache.dir / "auto-device.json"))["entries"].size() == 2);
  std::ofstream(cache.dir / "auto-device.json") << "{ not json";
  CHECK(run::decideAuto().reason.find("measured now") != std::string::npos);
  // Any spec but auto is taken as given.
  CHECK(run::openBackend("ref")->onGpu() == false);
  CHECK(run::openBackend("lavapipe")->onGpu() == true);
}

TEST_CASE("auto: the probe's work runs on both backends", "[core][backend][auto]") {
  const double ref = run::probeSeconds(test::refBackend());
  const double gpu = run::probeSeconds(test::gpuBackend());
  WARN("auto probe: reference kernels " << ref << " s, device " << gpu << " s");
  CHECK(ref > 0);
  CHECK(gpu > 0);
}
