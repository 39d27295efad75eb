#include "device_choice.h"

#include <charconv>

#include "error.h"

namespace dm::engine {

const char* deviceKindName(DeviceKind k) {
  switch (k) {
    case DeviceKind::Discrete:
      return "discrete GPU";
    case DeviceKind::Integrated:
      return "integrated GPU";
    case DeviceKind::Virtual:
      return "virtual GPU";
    case DeviceKind::Cpu:
      return "CPU";
    case DeviceKind::Other:
      return "other";
  }
  return "other";
}

namespace {

int rank(DeviceKind k) {
  switch (k) {
    case DeviceKind::Discrete:
      return 0;
    case DeviceKind::Integrated:
      return 1;
    case DeviceKind::Virtual:
      return 2;
    case DeviceKind::Cpu:
      return 3;
    case DeviceKind::Other:
      return 4;
  }
  return 4;
}

std::string listDevices(const std::vector<DeviceCandidate>& devices) {
  if (devices.empty()) return "no Vulkan devices found";
  std::string s = "devices:";
  for (std::size_t i = 0; i < devices.size(); ++i) {
    s += " [" + std::to_string(i) + "] " + devices[i].name + " (" + deviceKindName(devices[i].kind) +
         (devices[i].usable ? "" : ", unusable: " + devices[i].unusableReason) + ")";
  }
  return s;
}

// Best usable device whose kind passes `accept`, by rank then index; devices.size() when none.
template <class Accept>
std::size_t best(const std::vector<DeviceCandidate>& devices, Accept accept) {
  std::size_t found = devices.size();
  for (std::size_t i = 0; i < devices.size(); ++i) {
    if (!devices[i].usable || !accept(devices[i].kind)) continue;
    if (found == devices.size() || rank(devices[i].kind) < rank(devices[found].kind)) found = i;
  }
  return found;
}

}  // namespace

DeviceChoice chooseDevice(const std::vector<DeviceCandidate>& devices, const std::string& spec) {
  auto fail = [&](const std::string& why) {
    throw EngineError("device '" + spec + "': " + why + "; " + listDevices(devices));
  };
  std::size_t idx = devices.size();
  std::string reason;
  if (spec.empty() || spec == "auto") {
    idx = best(devices, [](DeviceKind) { return true; });
    if (idx == devices.size()) fail("no usable Vulkan device");
    reason = "auto: best usable device by type (discrete > integrated > virtual > CPU)";
  } else if (spec == "gpu") {
    idx = best(devices, [](DeviceKind k) { return k == DeviceKind::Discrete || k == DeviceKind::Integrated; });
    if (idx == devices.size()) fail("no usable discrete or integrated GPU");
    reason = "gpu: best discrete or integrated GPU";
  } else if (spec == "lavapipe" || spec == "cpu") {
    idx = best(devices, [](DeviceKind k) { return k == DeviceKind::Cpu; });
    if (idx == devices.size()) fail("no CPU Vulkan implementation (install mesa-vulkan-drivers for lavapipe)");
    reason = "lavapipe: the CPU implementation was asked for";
  } else {
    std::size_t n = 0;
    auto [ptr, ec] = std::from_chars(spec.data(), spec.data() + spec.size(), n);
    if (ec != std::errc() || ptr != spec.data() + spec.size()) fail("expected auto, gpu, lavapipe or a device index");
    if (n >= devices.size()) fail("index out of range");
    if (!devices[n].usable) fail("device is unusable: " + devices[n].unusableReason);
    idx = n;
    reason = "index " + spec + " was asked for";
  }
  return {idx, reason + " -> [" + std::to_string(idx) + "] " + devices[idx].name + " (" +
                   deviceKindName(devices[idx].kind) + ")"};
}

}  // namespace dm::engine
