// Densification from depth (paper 000 §4 names sparse SfM points as a limitation for thin cracks): each
// frame's aligned depth, subsampled, back-projected, moved to the world and fused in a voxel grid (the mean
// position and colour of the samples that fall in a voxel). Frames are added one at a time, so memory grows
// with the surface covered, not with the sequence. These points have no tracks: the voting sees them by
// frustum and depth test.
#pragma once
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <unordered_map>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"

namespace dm::sfm {

struct DensifyOptions {
  double voxelMm = 2.5;        // voxel edge (mm)
  int pixelStep = 0;           // sample every n-th pixel in x and y; 0: so samples are ~voxelMm/2 apart at the median depth
  int minSamples = 2;          // voxels with fewer samples are dropped (isolated noise)
  double maxDepthMm = 0;       // 0: no limit
  // Throws std::invalid_argument naming the option (config names) when a value is out of range.
  void check() const;
};

struct DenseCloud {
  std::vector<Eigen::Vector3f> points;           // world (mm)
  std::vector<std::array<std::uint8_t, 3>> rgb;  // colour
  std::vector<std::uint32_t> samples;            // depth samples fused into each point
};

class VoxelFusion {
 public:
  explicit VoxelFusion(const DensifyOptions& options);
  // `depth`: aligned depth (mm, 0 none) in `camera`'s geometry; `bgr`: the frame's image at the same size.
  void add(const geom::Camera& camera, const geom::Pose& worldToCamera, std::span<const float> depth, const cv::Mat& bgr);
  // Points in a deterministic order (by voxel key), whatever the order frames were added in.
  DenseCloud cloud() const;
  std::size_t voxels() const { return cells_.size(); }

 private:
  const std::vector<Eigen::Vector3d>& raysOf(const geom::Camera& camera);
  struct Cell {
    double x = 0, y = 0, z = 0;
    std::uint32_t r = 0, g = 0, b = 0, n = 0;  // colour sums: exact up to 16 million samples per voxel
  };
  DensifyOptions options_;
  std::unordered_map<std::uint64_t, Cell> cells_;  // nodes do not move when it grows
  // Undistorted rays of the last camera seen (unit depth; NaN x where undistortion fails), made once.
  geom::Camera rayCamera_;
  std::vector<Eigen::Vector3d> rays_;
};

}  // namespace dm::sfm
