#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/scale_map.h.
#include "iface/scale_map.h"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;
layout(std430, set = 0, binding = SM_BIND_DEPTH) readonly buffer DepthBuf { float depth[]; };
layout(std430, set = 0, binding = SM_BIND_RAYS) readonly buffer RayBuf { vec2 rays[]; };
layout(std430, set = 0, binding = SM_BIND_SX) writeonly buffer SxBuf { float sx[]; };
layout(std430, set = 0, binding = SM_BIND_SY) writeonly buffer SyBuf { float sy[]; };
layout(std430, set = 0, binding = SM_BIND_AREA) writeonly buffer AreaBuf { float area[]; };
layout(push_constant) uniform Push { ScaleMapParams p; };

float nan_value() { return uintBitsToFloat(0x7fc00000u); }

// Neighbour at offset o usable: inside, valid, and on the same surface as d.
bool usable(ivec2 at, float d) {
  if (at.x < 0 || at.y < 0 || at.x >= int(p.width) || at.y >= int(p.height)) return false;
  const float dn = depth[uint(at.y) * p.width + uint(at.x)];
  return dn > 0.0 && abs(dn - d) <= p.edge_abs_mm + p.edge_rel * d;
}

vec3 point_at(ivec2 at) {
  const uint i = uint(at.y) * p.width + uint(at.x);
  return depth[i] * vec3(rays[i], 1.0);
}

// Derivative of P along axis `step` by central or one-sided difference; false when neither side is usable.
bool derivative(ivec2 at, ivec2 step, float d, out vec3 dp) {
  const bool fwd = usable(at + step, d), back = usable(at - step, d);
  const float k = float(max(abs(step.x), abs(step.y)));
  if (fwd && back) dp = (point_at(at + step) - point_at(at - step)) / (2.0 * k);
  else if (fwd) dp = (point_at(at + step) - point_at(at)) / k;
  else if (back) dp = (point_at(at) - point_at(at - step)) / k;
  else return false;
  return true;
}

bool has_ray(ivec2 at) {
  if (at.x < 0 || at.y < 0 || at.x >= int(p.width) || at.y >= int(p.height)) return false;
  return !isnan(rays[uint(at.y) * p.width + uint(at.x)].x);
}

vec2 ray_at(ivec2 at) { return rays[uint(at.y) * p.width + uint(at.x)]; }

// Derivative of the ray map along `step`, central or one-sided; false when neither side has a ray.
bool ray_derivative(ivec2 at, ivec2 step, out vec2 dr) {
  const bool fwd = has_ray(at + step), back = has_ray(at - step);
  const float k = float(max(abs(step.x), abs(step.y)));
  if (fwd && back) dr = (ray_at(at + step) - ray_at(at - step)) / (2.0 * k);
  else if (fwd) dr = (ray_at(at + step) - ray_at(at)) / k;
  else if (back) dr = (ray_at(at) - ray_at(at - step)) / k;
  else return false;
  return true;
}

void main() {
  const uint i = (gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x) * gl_WorkGroupSize.x + gl_LocalInvocationID.x;
  if (i >= p.width * p.height) return;
  const float d = depth[i];
  const vec2 ray = rays[i];
  if (!(d > 0.0) || isnan(ray.x)) {
    sx[i] = nan_value();
    sy[i] = nan_value();
    area[i] = nan_value();
    return;
  }
  sx[i] = d / p.fx;
  sy[i] = d / p.fy;
  const ivec2 at = ivec2(int(i % p.width), int(i / p.width));
  vec3 du, dv;
  const int k = int(max(p.step, 1u));
  // The chords lie in the surface, so their cross product gives its normal without the finite-difference bias
  // of their lengths; the footprint on that tangent plane is d² / (|n . (x, y, 1)| fx fy).
  if (derivative(at, ivec2(k, 0), d, du) && derivative(at, ivec2(0, k), d, dv)) {
    const vec3 n = cross(du, dv);
    const float len = length(n);
    const float cosr = abs(dot(n, vec3(ray, 1.0))) / len;
    if (!(len > 0.0 && cosr > 0.0)) {
      area[i] = nan_value();
    } else if (p.distorted == 0u) {
      area[i] = d * d / (cosr * p.fx * p.fy);
    } else {
      vec2 ru, rv;
      const bool ok = ray_derivative(at, ivec2(k, 0), ru) && ray_derivative(at, ivec2(0, k), rv);
      const float jac = ok ? abs(ru.x * rv.y - ru.y * rv.x) : 0.0;
      area[i] = jac > 0.0 ? d * d * jac / cosr : nan_value();
    }
  } else {
    area[i] = nan_value();
  }
}
