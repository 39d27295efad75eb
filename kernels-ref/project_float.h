// The float projection through OpenCV's distortion model that the kernels use (shaders/distort_project.glsl),
// written once for the reference twins: camera-frame point q (z > 0) -> pixel (u, v).
#pragma once
#include "iface/common.h"

namespace dm::ref {

inline void projectFloat(const iface::vec4& intr, const iface::vec4& d0, const iface::vec4& d1, float qx, float qy,
                         float qz, float& u, float& v) {
  const float x = qx / qz, y = qy / qz;
  const float r2 = x * x + y * y;
  const float radial = (1.0f + r2 * (d0.x + r2 * (d0.y + r2 * d1.x))) / (1.0f + r2 * (d1.y + r2 * (d1.z + r2 * d1.w)));
  const float xd = x * radial + 2.0f * d0.z * x * y + d0.w * (r2 + 2.0f * x * x);
  const float yd = y * radial + d0.z * (r2 + 2.0f * y * y) + 2.0f * d0.w * x * y;
  u = intr.x * xd + intr.z;
  v = intr.y * yd + intr.w;
}

}  // namespace dm::ref
