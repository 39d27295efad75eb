#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/copy.h for the contract.
#include "iface/copy.h"

layout(local_size_x_id = SPEC_LOCAL_SIZE_X) in;

layout(std430, set = 0, binding = COPY_BIND_SRC) readonly buffer SrcBuf { vec4 src[]; };
layout(std430, set = 0, binding = COPY_BIND_DST) writeonly buffer DstBuf { vec4 dst[]; };
layout(push_constant) uniform Push { CopyParams p; };

void main() {
  const uint local_size = gl_WorkGroupSize.x;
  const uint group = gl_WorkGroupID.y * p.groups_x + gl_WorkGroupID.x;
  const uint first = group * local_size * COPY_ITEMS_PER_THREAD + gl_LocalInvocationID.x;
  for (uint i = 0u; i < COPY_ITEMS_PER_THREAD; ++i) {
    const uint q = first + i * local_size;
    if (q < p.count) dst[q] = src[q];
  }
}
