#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/project_vote.h.
#include "iface/project_vote.h"
#include "distort_project.glsl"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;
layout(std430, set = 0, binding = PV_BIND_POINTS) readonly buffer PointBuf { vec4 points[]; };
layout(std430, set = 0, binding = PV_BIND_TRACK_OFFSETS) readonly buffer TrackOffBuf { uint track_offsets[]; };
layout(std430, set = 0, binding = PV_BIND_TRACK_VIEWS) readonly buffer TrackViewBuf { uint track_views[]; };
layout(std430, set = 0, binding = PV_BIND_VIEWS) readonly buffer ViewBuf { ViewRecord views[]; };
layout(std430, set = 0, binding = PV_BIND_MASKS) readonly buffer MaskBuf { uint mask_words[]; };
layout(std430, set = 0, binding = PV_BIND_DEPTHS) readonly buffer DepthBuf { float depths[]; };
layout(std430, set = 0, binding = PV_BIND_COUNTS) buffer CountBuf { uint counts[]; };
layout(std430, set = 0, binding = PV_BIND_TASKS) readonly buffer TaskBuf { VoteTask tasks[]; };
layout(push_constant) uniform Push { ProjectVoteParams p; };

// Nearest pixel of a full-resolution coordinate in an image of `size` pixels (image `full` wide); -1 outside.
int lookup(float c, uint full, uint size) {
  precise const float s = (c + 0.5) * (float(size) / float(full)) - 0.5;
  const float r = floor(s + 0.5);
  return (r >= 0.0 && r < float(size)) ? int(r) : -1;
}

bool in_track(uint first, uint last, uint view) {
  for (uint k = first; k < last; ++k) {
    const uint v = track_views[k];
    if (v == view) return true;
    if (v > view) return false;  // ascending
  }
  return false;
}

// One (point, view) pair: the point's counts get this view's observation and hits. `may_track`: the task
// has a tracked point (uniform over the group; where it is false, two loads per pair are saved).
void vote(uint i, ViewRecord v, bool may_track) {
  const vec3 x = points[i].xyz;
  uint t0 = 0u, t1 = 0u;
  if (may_track) {  // a branch, not a select: the loads are skipped
    t0 = track_offsets[i];
    t1 = track_offsets[i + 1u];
  }
  const bool tracked = t1 > t0;
  if (tracked && !in_track(t0, t1, v.global_index)) return;
  precise const vec3 q = vec3(dot(v.r0.xyz, x) + v.r0.w, dot(v.r1.xyz, x) + v.r1.w, dot(v.r2.xyz, x) + v.r2.w);
  if (!(q.z > 0.0)) return;
  precise const float xn = q.x / q.z, yn = q.y / q.z;
  if (!(xn * xn + yn * yn <= v.r2_max)) return;
  const vec2 uv = distort_project(q, v.intr, v.dist0, v.dist1);
  const float u = uv.x, w = uv.y;
  const int mu = lookup(u, v.image_width, v.mask_width), mv = lookup(w, v.image_height, v.mask_height);
  if (mu < 0 || mv < 0) return;
  if (!tracked && v.depth_width > 0u) {
    const int du = lookup(u, v.image_width, v.depth_width), dv = lookup(w, v.image_height, v.depth_height);
    if (du < 0 || dv < 0) return;
    const float d = depths[v.depth_offset + uint(dv) * v.depth_width + uint(du)];
    if (!(d > 0.0) || abs(d - q.z) > v.tol_abs + v.tol_rel * q.z) return;  // hidden, or no depth to tell
  }
  const uint base = i * PV_COUNTS;
  atomicAdd(counts[base], 1u);
  const uint m = v.mask_offset * 2u + uint(mv) * v.mask_width + uint(mu);
  const uint bits = (mask_words[m >> 1u] >> ((m & 1u) * 16u)) & 0x1ffu;
  if (bits == 0u) return;
  atomicAdd(counts[base + 1u], 1u);
  for (uint k = 0u; k < PV_CLASSES; ++k)
    if ((bits & (1u << k)) != 0u) atomicAdd(counts[base + 2u + k], 1u);
}

void main() {
  const uint t = gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x;
  if (t >= p.task_count) return;
  const VoteTask task = tasks[t];
  const ViewRecord v = views[task.view];
  const bool may_track = task.tracked != 0u;
  for (uint k = gl_LocalInvocationID.x; k < task.count; k += gl_WorkGroupSize.x)
    vote(task.first + k - p.point_base, v, may_track);
}
