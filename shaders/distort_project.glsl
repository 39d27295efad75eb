// Camera-frame point q (z > 0) -> pixel through OpenCV's distortion model (k1 k2 p1 p2 in d0, k3 k4 k5 k6 in
// d1; fx fy cx cy in intr). Mirrored by kernels-ref/project_float.h.
vec2 distort_project(vec3 q, vec4 intr, vec4 d0, vec4 d1) {
  precise const float x = q.x / q.z, y = q.y / q.z;
  precise const float r2 = x * x + y * y;
  precise const float radial = (1.0 + r2 * (d0.x + r2 * (d0.y + r2 * d1.x))) / (1.0 + r2 * (d1.y + r2 * (d1.z + r2 * d1.w)));
  precise const float xd = x * radial + 2.0 * d0.z * x * y + d0.w * (r2 + 2.0 * x * x);
  precise const float yd = y * radial + d0.z * (r2 + 2.0 * y * y) + 2.0 * d0.w * x * y;
  precise const vec2 uv = vec2(intr.x * xd + intr.z, intr.y * yd + intr.w);
  return uv;
}
