#include "densify.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dm::sfm {

namespace {

// 21 bits per axis, offset so negative coordinates fit: +-2^20 voxels (2.6 km at 2.5 mm).
std::uint64_t key(std::int64_t x, std::int64_t y, std::int64_t z) {
  const std::int64_t o = 1 << 20;
  return (std::uint64_t(x + o) & 0x1FFFFF) | ((std::uint64_t(y + o) & 0x1FFFFF) << 21) | ((std::uint64_t(z + o) & 0x1FFFFF) << 42);
}

}  // namespace

void DensifyOptions::check() const {
  if (!(voxelMm > 0) || !std::isfinite(voxelMm)) throw std::invalid_argument("reconstruct.voxel_mm must be > 0 mm");
  if (pixelStep < 0) throw std::invalid_argument("reconstruct.pixel_step must be >= 0 (0: automatic)");
  if (minSamples < 1) throw std::invalid_argument("reconstruct.min_samples must be >= 1");
  if (!(maxDepthMm >= 0) || !std::isfinite(maxDepthMm)) throw std::invalid_argument("reconstruct.max_depth_mm must be >= 0 (0: no limit)");
}

VoxelFusion::VoxelFusion(const DensifyOptions& o) : options_(o) { o.check(); }

void VoxelFusion::add(const geom::Camera& cam, const geom::Pose& pose, std::span<const float> depth, const cv::Mat& bgr) {
  const std::size_t n = std::size_t(cam.width) * cam.height;
  if (depth.size() != n || bgr.cols != cam.width || bgr.rows != cam.height || bgr.type() != CV_8UC3)
    throw std::invalid_argument("densify: depth and image must match the camera's size");
  int step = options_.pixelStep;
  if (step <= 0) {
    std::vector<float> d;
    for (std::size_t i = 0; i < n; i += 97)
      if (depth[i] > 0) d.push_back(depth[i]);
    if (d.empty()) return;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    const double pxMm = d[d.size() / 2] / cam.fx;
    step = std::max(1, static_cast<int>(std::floor(0.5 * options_.voxelMm / pxMm)));
  }
  const geom::Pose toWorld = pose.inverse();
  const double inv = 1.0 / options_.voxelMm;
  const auto& rays = raysOf(cam);
  // Neighbouring samples mostly fall in the same voxel: look it up again only when the key changes.
  std::uint64_t lastKey = ~0ull;  // voxel keys use 63 bits
  Cell* last = nullptr;
  for (int y = step / 2; y < cam.height; y += step)
    for (int x = step / 2; x < cam.width; x += step) {
      const float d = depth[std::size_t(y) * cam.width + x];
      if (!(d > 0) || (options_.maxDepthMm > 0 && d > options_.maxDepthMm)) continue;
      const Eigen::Vector3d& r = rays[std::size_t(y) * cam.width + x];
      if (std::isnan(r.x())) continue;
      const Eigen::Vector3d p = toWorld.apply(r * d);
      const std::uint64_t k = key(std::llround(std::floor(p.x() * inv)), std::llround(std::floor(p.y() * inv)),
                                  std::llround(std::floor(p.z() * inv)));
      if (k != lastKey) {
        last = &cells_[k];
        lastKey = k;
      }
      Cell& c = *last;
      c.x += p.x();
      c.y += p.y();
      c.z += p.z();
      const auto& px = bgr.at<cv::Vec3b>(y, x);
      c.b += px[0];
      c.g += px[1];
      c.r += px[2];
      ++c.n;
    }
}

const std::vector<Eigen::Vector3d>& VoxelFusion::raysOf(const geom::Camera& cam) {
  const auto& a = rayCamera_;
  if (!rays_.empty() && a.width == cam.width && a.height == cam.height && a.fx == cam.fx && a.fy == cam.fy &&
      a.cx == cam.cx && a.cy == cam.cy && a.dist == cam.dist)
    return rays_;
  rayCamera_ = cam;
  rays_.assign(std::size_t(cam.width) * cam.height, Eigen::Vector3d(NAN, NAN, NAN));
#pragma omp parallel for schedule(static)
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      if (const auto r = cam.unproject({double(x), double(y)})) rays_[std::size_t(y) * cam.width + x] = *r;
  return rays_;
}

DenseCloud VoxelFusion::cloud() const {
  std::vector<std::pair<std::uint64_t, const Cell*>> kept;
  kept.reserve(cells_.size());
  for (const auto& [k, c] : cells_)
    if (c.n >= static_cast<std::uint32_t>(options_.minSamples)) kept.emplace_back(k, &c);
  std::sort(kept.begin(), kept.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  DenseCloud out;
  out.points.reserve(kept.size());
  out.rgb.reserve(kept.size());
  out.samples.reserve(kept.size());
  for (const auto& [k, cp] : kept) {
    const Cell& c = *cp;
    out.points.emplace_back(float(c.x / c.n), float(c.y / c.n), float(c.z / c.n));
    out.rgb.push_back({std::uint8_t(c.r / c.n), std::uint8_t(c.g / c.n), std::uint8_t(c.b / c.n)});
    out.samples.push_back(c.n);
  }
  return out;
}

}  // namespace dm::sfm
