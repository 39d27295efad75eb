#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/depth_warp.h: the project dispatch.
#include "iface/depth_warp.h"
#include "distort_project.glsl"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;
layout(std430, set = 0, binding = DWP_BIND_DEPTH) readonly buffer DepthBuf { uint depth_words[]; };
layout(std430, set = 0, binding = DWP_BIND_RAYS) readonly buffer RayBuf { vec2 rays[]; };
layout(std430, set = 0, binding = DWP_BIND_VERTS) writeonly buffer VertBuf { vec4 verts[]; };
layout(push_constant) uniform Push { DepthProjectParams p; };

void main() {
  const uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  const uint n = p.depth_width * p.depth_height;
  if (i >= n) return;
  const uint d = (depth_words[i >> 1u] >> ((i & 1u) * 16u)) & 0xffffu;
  const vec2 ray = rays[i];
  if (d == 0u || isnan(ray.x) || isnan(ray.y)) {
    verts[i] = vec4(0.0);
    return;
  }
  precise const vec3 pd = float(d) * p.t.w * vec3(ray, 1.0);
  precise const vec3 q = vec3(dot(p.r0.xyz, pd), dot(p.r1.xyz, pd), dot(p.r2.xyz, pd)) + p.t.xyz;
  if (!(q.z > 0.0)) {
    verts[i] = vec4(0.0);
    return;
  }
  verts[i] = vec4(distort_project(q, p.intr, p.dist0, p.dist1), q.z, 1.0);
}
