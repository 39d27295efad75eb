#include "kernels_fingerprint.h"

#include <cstdint>
#include <cstdio>
#include <span>

#include "area_integrate.spv.h"
#include "copy.spv.h"
#include "depth_warp_project.spv.h"
#include "depth_warp_raster.spv.h"
#include "depth_warp_raster64.spv.h"
#include "depth_warp_resolve.spv.h"
#include "project_vote.spv.h"
#include "scale_map.spv.h"

namespace dm::engine {

std::string kernelsFingerprint() {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a offset basis
  auto add = [&](std::span<const std::uint32_t> words) {
    for (std::uint32_t w : words)
      for (int b = 0; b < 4; ++b) {
        h ^= (w >> (8 * b)) & 0xffu;
        h *= 0x100000001b3ull;  // FNV prime
      }
  };
  add(area_integrate_spirv);
  add(copy_spirv);
  add(depth_warp_project_spirv);
  add(depth_warp_raster_spirv);
  add(depth_warp_raster64_spirv);
  add(depth_warp_resolve_spirv);
  add(project_vote_spirv);
  add(scale_map_spirv);
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
  return out;
}

}  // namespace dm::engine
