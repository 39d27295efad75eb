// Which points a view may see, so that project_vote's work grows with the views that see each point rather
// than with every view of a batch (points x views). The points are sorted into a grid of cells (each cell a run
// of consecutive points in the sorted order, cells in Morton order so neighbouring cells are near in memory),
// each cell with the tight box of its points. A view's frustum is the image's field of view (its border
// unprojected through the lens model, with a margin), in front of the camera, inside the lens model's
// monotonic range, and, for untracked points in a view with depth, between the nearest and the farthest depth
// the view measured widened by the depth test's tolerance. A cell whose box lies wholly outside one of those
// planes is skipped. Conservative: a point in no selected cell could get no count from the view, so culled
// and unculled votes are identical (tests/host/vote/cull_test.cpp).
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"
#include "iface/project_vote.h"

namespace dm::vote {

struct Frustum {
  geom::Pose pose;                          // world -> camera
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;  // normalized image coordinates x/z, y/z
  double zNear = 0, zFar = 0;               // camera z (mm); zFar <= 0: unbounded
};

struct DepthTest {
  float minMm = 0, maxMm = 0;  // the nearest and farthest valid depth the view measured
  float tolAbsMm = 0, tolRel = 0;
};

// `r2max`: geom::Camera::maxRadius2(). `depth`: set when the view's points are all depth-tested (untracked).
Frustum viewFrustum(const geom::Camera& camera, const geom::Pose& pose, double r2max,
                    const std::optional<DepthTest>& depth);

// The nearest and farthest valid (> 0) depth of a map; nullopt when it has none.
std::optional<std::pair<float, float>> depthRange(std::span<const float> depth);

class PointGrid {
 public:
  // `cellMm` 0: chosen so that an occupied cell holds about 1024 points.
  explicit PointGrid(std::span<const iface::vec4> points, double cellMm = 0);

  std::span<const std::uint32_t> order() const { return order_; }  // sorted position -> input index
  std::size_t cells() const { return boxes_.size(); }
  double cellMm() const { return cellMm_; }

  // Appends tasks covering the sorted positions of every cell that meets the frustum (runs of adjacent cells
  // merged, then cut into tasks of at most `maxTask` points) for batch view `view`; returns the points covered.
  std::uint64_t cull(const Frustum& frustum, std::uint32_t view, std::uint32_t maxTask,
                     std::vector<iface::VoteTask>& tasks) const;

 private:
  struct Box {
    float lo[3], hi[3];
  };
  double cellMm_ = 0;
  std::vector<std::uint32_t> order_;
  std::vector<std::uint32_t> start_;  // cells + 1: first sorted position of each cell
  std::vector<Box> boxes_;
};

}  // namespace dm::vote
