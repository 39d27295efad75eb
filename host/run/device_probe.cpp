#include "device_probe.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>
#include <vector>

#include "core/version.h"
#include "engine/context.h"
#include "engine/device_choice.h"
#include "engine/error.h"
#include "engine/kernels_fingerprint.h"
#include "geom/pose.h"
#include "io/atomic_write.h"
#include "scale/align.h"
#include "synth/sensor.h"
#include "vote/vote.h"

namespace dm::run {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

// The probe's own version, in the cache key: a decision measured on another probe's work is not reused.
constexpr const char* kProbeVersion = "2";
constexpr int kProbeW = 1920, kProbeH = 1080, kProbeViews = 12;

// A frame of the Femto Bolt-like rig at 1920x1080 on a wall 650 mm away, and 400k wall points seen by 12 views
// with random masks: the kind of work the frames and vote stages give the kernels.
struct ProbeWork {
  synth::Sensor sensor = synth::femtoBoltLike(kProbeW, kProbeH, 512, 512);
  std::vector<std::uint16_t> depth;
  std::vector<iface::vec4> points;
  std::vector<std::vector<std::uint16_t>> masks;
  std::vector<vote::View> views;
  ProbeWork() {
    depth.resize(512 * 512);
    for (int v = 0; v < 512; ++v)
      for (int u = 0; u < 512; ++u) {
        const auto r = sensor.depth.unproject(Eigen::Vector2d(u, v));
        const double z = r ? 650.0 / (1.0 + 0.3 * r->x()) : 0;
        depth[static_cast<std::size_t>(v) * 512 + u] = static_cast<std::uint16_t>(z > 0 && z < 3000 ? std::lround(z) : 0);
      }
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> x(0, 1500), y(0, 800);
    for (int i = 0; i < 400000; ++i) points.push_back({x(rng), y(rng), 0, 1});
    masks.resize(kProbeViews);
    for (int k = 0; k < kProbeViews; ++k) {
      masks[k].resize(kProbeW * kProbeH);
      for (auto& m : masks[k]) m = static_cast<std::uint16_t>(rng() % 9 == 0 ? 1u << (rng() % 9) : 0u);
      vote::View view;
      view.camera = sensor.rgb;
      view.pose = geom::lookAt(Eigen::Vector3d(400 + 70 * k, 400, 650), Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(0, 1, 0));
      view.globalIndex = static_cast<std::uint32_t>(k);
      view.maskWidth = kProbeW;
      view.maskHeight = kProbeH;
      view.mask = masks[k];
      views.push_back(view);
    }
  }
};

std::string cacheFile() {
  const std::string dir = engine::defaultCacheDir();
  return dir.empty() ? std::string() : dir + "/auto-device.json";
}

}  // namespace

double probeSeconds(Backend& backend) {
  static const ProbeWork w;
  scale::Aligner aligner(backend, w.sensor.depth, w.sensor.rgb, w.sensor.depthToRgb, 1.0);
  // Warm-up: the first dispatch of each kernel compiles its pipeline (tens of ms on lavapipe), not timed.
  aligner.alignMaps(w.depth);
  vote::countVotes(backend, std::span(w.points).first(1000), {}, {}, w.views, {});
  const auto t0 = Clock::now();
  // Two frames at a time, as the frames stage aligns them: the reference kernels then use both cores too. Timed
  // one frame at a time, a CPU Vulkan driver (threads of its own) looked twice as fast against them as it is in
  // a run.
#pragma omp parallel for schedule(dynamic, 1) num_threads(2)
  for (int i = 0; i < 4; ++i) aligner.alignMaps(w.depth);
  vote::countVotes(backend, w.points, {}, {}, w.views, {});
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

AutoDecision decideAuto() {
  std::vector<engine::DeviceInfo> devices;
  try {
    devices = engine::Context::enumerate();
  } catch (const engine::EngineError& e) {
    return {"ref", std::string("auto: no Vulkan (") + e.what() + ") -> reference kernels"};
  }
  std::vector<engine::DeviceCandidate> candidates;
  for (const auto& d : devices) candidates.push_back({d.name, d.kind, d.usable, d.unusableReason});
  engine::DeviceChoice choice;
  try {
    choice = engine::chooseDevice(candidates, "auto");
  } catch (const engine::EngineError& e) {
    return {"ref", std::string("auto: no usable Vulkan device (") + e.what() + ") -> reference kernels"};
  }
  const engine::DeviceInfo& d = devices[choice.index];
  const std::string index = std::to_string(choice.index);
  if (d.kind != engine::DeviceKind::Cpu) return {index, choice.reason};

  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  // The validation layer slows the device path several times: a decision made under it is kept apart.
  const char* validation = std::getenv("DEFECTMAP_VALIDATION");
  const bool validated = validation && *validation && std::string(validation) != "0";  // as the engine reads it
  const std::string key = d.name + " | " + d.driverName + " " + d.driverInfo + " | " + std::to_string(cores) + " cores | " +
                          projectVersion() + " | kernels " + engine::kernelsFingerprint() + " | probe " + kProbeVersion +
                          (validated ? " | validation" : "");
  const std::string file = cacheFile();
  auto decision = [&](double refSeconds, double devSeconds, const std::string& when) {
    const bool ref = refSeconds < devSeconds;
    char buf[256];
    std::snprintf(buf, sizeof buf, "reference kernels %.2f s, %s %.2f s on the probe (%s, %u cores)", refSeconds,
                  d.name.c_str(), devSeconds, when.c_str(), cores);
    return AutoDecision{ref ? "ref" : index, std::string("auto: the only Vulkan device is a CPU implementation; ") + buf +
                                                 " -> " + (ref ? "reference kernels" : "[" + index + "] " + d.name)};
  };
  // The file: {"format": "defectmap-auto-device", "entries": {KEY: {reference_s, device_s, measured}}}.
  json cached = json::object();
  if (!file.empty()) {
    try {
      std::ifstream in(file);
      if (in) {
        const json j = json::parse(in);
        if (j.at("format") == "defectmap-auto-device") cached = j.at("entries");
        if (cached.contains(key)) {
          const json& e = cached.at(key);
          return decision(e.at("reference_s").get<double>(), e.at("device_s").get<double>(),
                          "measured " + e.at("measured").get<std::string>() + ", " + file);
        }
      }
    } catch (const std::exception&) {
      cached = json::object();  // unreadable: measured again, and the file rewritten
    }
  }
  spdlog::info("device: auto: probing the reference kernels and {} once on this machine", d.name);
  const auto ref = Backend::reference();
  const auto dev = Backend::open(index);
  // Alternate, best of two each: the machine may be busy with something else for one of them.
  double refSeconds = probeSeconds(*ref), devSeconds = probeSeconds(*dev);
  refSeconds = std::min(refSeconds, probeSeconds(*ref));
  devSeconds = std::min(devSeconds, probeSeconds(*dev));
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  if (!file.empty()) {
    try {
      fs::create_directories(fs::path(file).parent_path());
      cached[key] = {{"reference_s", refSeconds}, {"device_s", devSeconds}, {"measured", date}};
      io::writeAtomic(file, json{{"format", "defectmap-auto-device"}, {"entries", cached}}.dump(1));
    } catch (const std::exception& e) {
      spdlog::warn("device: auto: cannot remember the probe in {}: {}", file, e.what());
    }
  }
  return decision(refSeconds, devSeconds, std::string("measured now, ") + (file.empty() ? "not cached" : "cached in " + file));
}

std::unique_ptr<Backend> openBackend(const std::string& given, std::string* reason) {
  const std::string spec = Backend::resolveSpec(given);
  if (spec != "auto") return Backend::open(spec);
  const AutoDecision a = decideAuto();
  spdlog::info("device: {}", a.reason);
  if (reason) *reason = a.reason;
  return Backend::open(a.spec);
}

}  // namespace dm::run
