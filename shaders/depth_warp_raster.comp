#version 450
#extension GL_GOOGLE_include_directive : require
// See iface/depth_warp.h: the raster dispatch in two passes (pass 1 keys, pass 2 winners), for devices
// without 64-bit buffer atomics.
#include "iface/depth_warp.h"
#include "depth_warp_tri.glsl"

layout(std430, set = 0, binding = DWR_BIND_KEYS) coherent buffer KeyBuf { uint keys[]; };
layout(std430, set = 0, binding = DWR_BIND_WINNER) buffer WinBuf { uint winner[]; };

#include "depth_warp_cover.glsl"

void covered_pixel(uint px, uint key, uint t) {
  if (p.pass == 1u) atomicMin(keys[px], key);
  else if (keys[px] == key) atomicMin(winner[px], t);
}
