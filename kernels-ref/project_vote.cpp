#include "project_vote.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "project_float.h"

namespace dm::ref {

using namespace dm::iface;

namespace {
int lookup(float c, std::uint32_t full, std::uint32_t size) {
  const float s = (c + 0.5f) * (static_cast<float>(size) / static_cast<float>(full)) - 0.5f;
  const float r = std::floor(s + 0.5f);
  return (r >= 0.0f && r < static_cast<float>(size)) ? static_cast<int>(r) : -1;
}
}  // namespace

void projectVote(std::span<const vec4> points, std::span<const std::uint32_t> offsets,
                 std::span<const std::uint32_t> trackViews, std::span<const ViewRecord> views,
                 std::span<const std::uint32_t> masks, std::span<const float> depths, std::span<std::uint32_t> counts) {
  const std::size_t n = points.size();
  if (offsets.size() != n + 1 || counts.size() != n * PV_COUNTS || (n > 0 && offsets[n] > trackViews.size()))
    throw std::invalid_argument("project_vote: " + std::to_string(n) + " points need " + std::to_string(n + 1) +
                                " track offsets and " + std::to_string(n * PV_COUNTS) + " counts");
  for (const ViewRecord& v : views) {
    if ((v.mask_offset * 2ull + std::uint64_t(v.mask_width) * v.mask_height + 1) / 2 > masks.size() ||
        (v.depth_width > 0 && v.depth_offset + std::uint64_t(v.depth_width) * v.depth_height > depths.size()))
      throw std::invalid_argument("project_vote: view " + std::to_string(v.global_index) +
                                  " overruns the mask or depth data");
  }
  for (std::size_t i = 0; i < n; ++i) {
    const vec4 x = points[i];
    const std::uint32_t t0 = offsets[i], t1 = offsets[i + 1];
    const bool tracked = t1 > t0;
    std::uint32_t* c = &counts[i * PV_COUNTS];
    for (const ViewRecord& v : views) {
      if (tracked && !std::binary_search(trackViews.begin() + t0, trackViews.begin() + t1, v.global_index)) continue;
      const float qx = v.r0.x * x.x + v.r0.y * x.y + v.r0.z * x.z + v.r0.w;
      const float qy = v.r1.x * x.x + v.r1.y * x.y + v.r1.z * x.z + v.r1.w;
      const float qz = v.r2.x * x.x + v.r2.y * x.y + v.r2.z * x.z + v.r2.w;
      if (!(qz > 0.0f)) continue;
      float u, w;
      projectFloat(v.intr, v.dist0, v.dist1, qx, qy, qz, u, w);
      const int mu = lookup(u, v.image_width, v.mask_width), mv = lookup(w, v.image_height, v.mask_height);
      if (mu < 0 || mv < 0) continue;
      if (!tracked && v.depth_width > 0) {
        const int du = lookup(u, v.image_width, v.depth_width), dv = lookup(w, v.image_height, v.depth_height);
        if (du < 0 || dv < 0) continue;
        const float d = depths[v.depth_offset + static_cast<std::size_t>(dv) * v.depth_width + du];
        if (!(d > 0.0f) || std::abs(d - qz) > v.tol_abs + v.tol_rel * qz) continue;
      }
      c[0] += 1;
      const std::size_t m = v.mask_offset * 2ull + static_cast<std::size_t>(mv) * v.mask_width + mu;
      const std::uint32_t bits = (masks[m >> 1] >> ((m & 1) * 16)) & 0xffffu;
      if (bits & 0x1ffu) c[1] += 1;
      for (std::uint32_t k = 0; k < PV_CLASSES; ++k)
        if (bits & (1u << k)) c[2 + k] += 1;
    }
  }
}

}  // namespace dm::ref
