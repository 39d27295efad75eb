// Which physical device a run uses. Pure logic over a list of device descriptions, so it is tested
// without Vulkan. Spec (from --device or DEFECTMAP_DEVICE):
//   auto      discrete GPU > integrated GPU > virtual GPU > CPU (lavapipe); ties: lowest index
//   gpu       the best discrete or integrated GPU; an error when there is none
//   lavapipe  a CPU implementation (Mesa lavapipe, or any VK_PHYSICAL_DEVICE_TYPE_CPU device)
//   N         the device with enumeration index N
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace dm::engine {

enum class DeviceKind { Discrete, Integrated, Virtual, Cpu, Other };

const char* deviceKindName(DeviceKind k);

struct DeviceCandidate {
  std::string name;
  DeviceKind kind = DeviceKind::Other;
  bool usable = true;          // has a compute queue and the features the engine needs
  std::string unusableReason;  // why not, when !usable
};

struct DeviceChoice {
  std::size_t index = 0;
  std::string reason;  // one line for the log: why this device
};

// Throws EngineError naming the spec and the devices seen when no device satisfies the spec.
DeviceChoice chooseDevice(const std::vector<DeviceCandidate>& devices, const std::string& spec);

}  // namespace dm::engine
