// The device a run uses. `auto` takes the best GPU; where the only Vulkan devices are CPU implementations
// (Mesa lavapipe), it takes lavapipe or the reference kernels, whichever runs the pipeline's kernel-bound work
// (depth_warp + scale_map of a frame, project_vote over a wall of points) faster on this machine: measured once
// by a probe of about a second per backend, and remembered in the cache folder (auto-device.json, keyed by
// the device, its driver, the machine's core count and defectmap's version). With no Vulkan driver at all,
// `auto` is the reference kernels.
#pragma once
#include <memory>
#include <string>

#include "core/backend.h"

namespace dm::run {

struct AutoDecision {
  std::string spec;    // "ref", or a device index
  std::string reason;  // one line for the log and `defectmap info`
};

// What `auto` means on this machine (may run the probe; then writes the cache).
AutoDecision decideAuto();
// The seconds the probe's work takes on `backend` (after a warm-up that compiles its pipelines).
double probeSeconds(Backend& backend);
// Backend::open with `auto` decided as above; any other spec as Backend::open takes it.
std::unique_ptr<Backend> openBackend(const std::string& spec, std::string* reason = nullptr);

}  // namespace dm::run
