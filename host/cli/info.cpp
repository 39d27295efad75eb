// `defectmap info`: the Vulkan devices, their limits, and which one `auto` (or --device) picks and why.
#include <cstdio>
#include <stdexcept>

#include "commands.h"
#include "core/backend.h"
#include "engine/context.h"
#include "engine/device_choice.h"
#include "engine/error.h"
#include "run/device_probe.h"

namespace dm::cli {

namespace {

void printDevice(const engine::DeviceInfo& d) {
  const engine::DeviceLimits& l = d.limits;
  std::printf("[%u] %s\n", d.index, d.name.c_str());
  std::printf("    type                 %s\n", engine::deviceKindName(d.kind));
  std::printf("    driver               %s %s\n", d.driverName.c_str(), d.driverInfo.c_str());
  std::printf("    api                  Vulkan %s\n", engine::versionString(d.apiVersion).c_str());
  std::printf("    vendor:device        %04x:%04x\n", d.vendorId, d.deviceId);
  if (!d.usable) {
    std::printf("    unusable             %s\n", d.unusableReason.c_str());
    return;
  }
  std::printf("    subgroup size        %u\n", l.subgroupSize);
  std::printf("    shared memory        %u bytes\n", l.maxSharedMemoryBytes);
  std::printf("    storage buffer range %llu bytes (%.0f MiB)\n",
              static_cast<unsigned long long>(l.deviceStorageBufferRange), l.deviceStorageBufferRange / 1048576.0);
  std::printf("    storage alignment    %llu bytes\n",
              static_cast<unsigned long long>(l.minStorageBufferOffsetAlignment));
  std::printf("    work groups          %u x %u x %u (count), %u invocations\n", l.maxWorkGroupCount[0],
              l.maxWorkGroupCount[1], l.maxWorkGroupCount[2], l.maxWorkGroupInvocations);
  std::printf("    push constants       %u bytes\n", l.maxPushConstantsSize);
  std::printf("    64-bit atomics       %s\n", l.bufferInt64Atomics ? "yes (depth_warp rasters in one pass)"
                                                                   : "no (depth_warp rasters in two passes)");
  if (l.timestampValidBits)
    std::printf("    timestamps           %u valid bits, period %g ns\n", l.timestampValidBits, l.timestampPeriodNs);
  else
    std::printf("    timestamps           not supported on the compute queue\n");
  std::printf("    device-local memory  %.1f GiB\n", l.deviceLocalBytes / 1073741824.0);
}

}  // namespace

Handler addInfo(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "List the Vulkan devices with their limits and say which one a run would use");
  cmd->footer("Example:\n  defectmap info\n  DEFECTMAP_DEVICE=lavapipe defectmap info");
  auto device = std::make_shared<std::string>();
  addDeviceOption(cmd, *device);
  return [device] {
    const std::string spec = Backend::resolveSpec(*device);
    if (!Backend::validSpec(spec))
      throw std::invalid_argument("DEFECTMAP_DEVICE '" + spec + "': expected auto, gpu, lavapipe, ref or a device index");
    std::vector<engine::DeviceInfo> devices;
    try {
      devices = engine::Context::enumerate();
    } catch (const engine::EngineError& e) {
      std::printf("Vulkan: not available: %s\n", e.what());
      if (spec == "ref" || spec == "auto") {
        std::printf("choice: reference kernels (no Vulkan)%s\n", spec == "ref" ? ", as --device ref asks" : ": auto");
        return 0;
      }
      std::printf("The reference kernels still run: use --device ref (auto takes them too).\n");
      return 1;
    }
    std::printf("Vulkan devices: %zu\n", devices.size());
    std::vector<engine::DeviceCandidate> candidates;
    for (const auto& d : devices) {
      printDevice(d);
      candidates.push_back({d.name, d.kind, d.usable, d.unusableReason});
    }
    if (spec == "ref") {
      std::printf("choice: reference kernels (no Vulkan), as --device ref asks\n");
      return 0;
    }
    if (spec == "auto") {  // a GPU; or, with only CPU implementations, whichever of lavapipe and ref is faster here
      std::fflush(stdout);
      std::printf("choice: %s\n", run::decideAuto().reason.c_str());
      return 0;
    }
    try {
      std::printf("choice: %s\n", engine::chooseDevice(candidates, spec).reason.c_str());
    } catch (const engine::EngineError& e) {
      std::printf("choice: none: %s\n", e.what());
      return 1;
    }
    return 0;
  };
}

}  // namespace dm::cli
