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

void checkInputs(std::size_t n, std::span<const std::uint32_t> offsets, std::span<const std::uint32_t> trackViews,
                 std::span<const ViewRecord> views, std::span<const std::uint32_t> masks, std::span<const float> depths,
                 std::span<const VoteTask> tasks, std::span<std::uint32_t> counts) {
  if (offsets.size() != n + 1 || counts.size() != n * PV_COUNTS || (n > 0 && offsets[n] > trackViews.size()))
    throw std::invalid_argument("project_vote: " + std::to_string(n) + " points need " + std::to_string(n + 1) +
                                " track offsets and " + std::to_string(n * PV_COUNTS) + " counts");
  for (const ViewRecord& v : views) {
    if ((v.mask_offset * 2ull + std::uint64_t(v.mask_width) * v.mask_height + 1) / 2 > masks.size() ||
        (v.depth_width > 0 && v.depth_offset + std::uint64_t(v.depth_width) * v.depth_height > depths.size()))
      throw std::invalid_argument("project_vote: view " + std::to_string(v.global_index) +
                                  " overruns the mask or depth data");
  }
  for (const VoteTask& t : tasks)
    if (t.view >= views.size() || std::uint64_t(t.first) + t.count > n)
      throw std::invalid_argument("project_vote: task (view " + std::to_string(t.view) + ", points " +
                                  std::to_string(t.first) + "+" + std::to_string(t.count) + ") is outside the " +
                                  std::to_string(views.size()) + " views and " + std::to_string(n) + " points");
}

void votePair(const vec4& x, bool tracked, std::span<const std::uint32_t> track, const ViewRecord& v,
              std::span<const std::uint32_t> masks, std::span<const float> depths, std::uint32_t* c) {
  if (tracked && !std::binary_search(track.begin(), track.end(), v.global_index)) return;
  const float qx = v.r0.x * x.x + v.r0.y * x.y + v.r0.z * x.z + v.r0.w;
  const float qy = v.r1.x * x.x + v.r1.y * x.y + v.r1.z * x.z + v.r1.w;
  const float qz = v.r2.x * x.x + v.r2.y * x.y + v.r2.z * x.z + v.r2.w;
  if (!(qz > 0.0f)) return;
  const float xn = qx / qz, yn = qy / qz;
  if (!(xn * xn + yn * yn <= v.r2_max)) return;
  float u, w;
  projectFloat(v.intr, v.dist0, v.dist1, qx, qy, qz, u, w);
  const int mu = lookup(u, v.image_width, v.mask_width), mv = lookup(w, v.image_height, v.mask_height);
  if (mu < 0 || mv < 0) return;
  if (!tracked && v.depth_width > 0) {
    const int du = lookup(u, v.image_width, v.depth_width), dv = lookup(w, v.image_height, v.depth_height);
    if (du < 0 || dv < 0) return;
    const float d = depths[v.depth_offset + static_cast<std::size_t>(dv) * v.depth_width + du];
    if (!(d > 0.0f) || std::abs(d - qz) > v.tol_abs + v.tol_rel * qz) return;
  }
  c[0] += 1;
  const std::size_t m = v.mask_offset * 2ull + static_cast<std::size_t>(mv) * v.mask_width + mu;
  const std::uint32_t bits = (masks[m >> 1] >> ((m & 1) * 16)) & 0x1ffu;
  if (!bits) return;
  c[1] += 1;
  for (std::uint32_t k = 0; k < PV_CLASSES; ++k)
    if (bits & (1u << k)) c[2 + k] += 1;
}

}  // namespace

void projectVote(std::span<const vec4> points, std::span<const std::uint32_t> offsets,
                 std::span<const std::uint32_t> trackViews, std::span<const ViewRecord> views,
                 std::span<const std::uint32_t> masks, std::span<const float> depths, std::span<const VoteTask> tasks,
                 std::span<std::uint32_t> counts) {
  checkInputs(points.size(), offsets, trackViews, views, masks, depths, tasks, counts);
  for (const VoteTask& t : tasks)
    for (std::uint32_t i = t.first; i < t.first + t.count; ++i) {
      const std::uint32_t t0 = offsets[i], t1 = offsets[i + 1];
      votePair(points[i], t1 > t0, trackViews.subspan(t0, t1 - t0), views[t.view], masks, depths, &counts[i * PV_COUNTS]);
    }
}

}  // namespace dm::ref
