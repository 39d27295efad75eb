// project_vote at scale: points on a 6 m x 2 m wall, views walking along it (1920x1080 masks with defect-like
// blobs, aligned depth at quarter resolution), uploaded in batches of up to 64 views that fit one binding. Untracked
// points (frustum + depth test): the heavier path. The points are in the voting grid's order (vote::PointGrid, the
// order vote::run uploads them in), or in random order, where neighbouring threads' points lie anywhere on the
// wall. The GPU counts are compared with the reference on the first sizes before anything is reported as verified.
#include "cases/vote_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "engine/context.h"
#include "engine/kernels/project_vote.h"
#include "harness.h"
#include "kernels-ref/project_vote.h"
#include "synth/sensor.h"
#include "vote/cull.h"
#include "vote/vote.h"

namespace dm::bench {

namespace {

struct World {
  std::vector<iface::vec4> points;
  std::vector<std::uint32_t> offsets;
  std::vector<geom::Pose> poses;
  geom::Camera cam, depthCam;
};

World makeWorld(std::size_t nPoints, std::size_t nViews, VoteOrder order) {
  World w;
  w.cam = synth::femtoBoltLike(1920, 1080, 512, 512).rgb;
  w.depthCam = w.cam.scaled(0.25);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0, 1);
  for (std::size_t i = 0; i < nPoints; ++i) w.points.push_back({6000 * u(rng), 2000 * u(rng), 0, 1});
  if (order == VoteOrder::Grid) {
    const vote::PointGrid grid(w.points);
    std::vector<iface::vec4> sorted;
    sorted.reserve(nPoints);
    for (std::uint32_t i : grid.order()) sorted.push_back(w.points[i]);
    w.points = std::move(sorted);
  }
  w.offsets.assign(nPoints + 1, 0);
  for (std::size_t k = 0; k < nViews; ++k) {
    const double x = 6000.0 * (k + 0.5) / nViews;
    w.poses.push_back(geom::lookAt(Eigen::Vector3d(x, 1000, 600), Eigen::Vector3d(0, 0.3 * std::sin(k * 0.7), -1),
                                   Eigen::Vector3d(0, 1, 0)));
  }
  return w;
}

// One batch of views with their masks (blobs every ~150 px) and depth (the wall's true depth).
struct BatchData {
  std::vector<std::vector<std::uint16_t>> masks;
  std::vector<std::vector<float>> depths;
  std::vector<vote::View> views;
};

BatchData makeBatch(const World& w, std::size_t first, std::size_t last) {
  BatchData b;
  b.masks.resize(last - first);
  b.depths.resize(last - first);
  for (std::size_t k = first; k < last; ++k) {
    auto& m = b.masks[k - first];
    m.assign(static_cast<std::size_t>(w.cam.width) * w.cam.height, 0);
    for (int y = 0; y < w.cam.height; ++y)
      for (int x = 0; x < w.cam.width; ++x) {
        const int cx = (x / 150) * 150 + 75, cy = (y / 150) * 150 + 75;
        if ((x - cx) * (x - cx) + (y - cy) * (y - cy) < 900)
          m[static_cast<std::size_t>(y) * w.cam.width + x] =
              static_cast<std::uint16_t>(1u << ((x / 150 + y / 150 + k) % 9));
      }
    auto& d = b.depths[k - first];
    d.assign(static_cast<std::size_t>(w.depthCam.width) * w.depthCam.height, 0);
    const geom::Pose& p = w.poses[k];
    for (int y = 0; y < w.depthCam.height; ++y)
      for (int x = 0; x < w.depthCam.width; ++x) {
        const auto r = w.depthCam.unproject(Eigen::Vector2d(x, y));
        const Eigen::Vector3d dw = p.R.transpose() * *r;
        const double t = -p.center().z() / dw.z();
        if (t > 0) d[static_cast<std::size_t>(y) * w.depthCam.width + x] = static_cast<float>(t * r->z());
      }
  }
  for (std::size_t k = first; k < last; ++k) {
    vote::View v;
    v.camera = w.cam;
    v.pose = w.poses[k];
    v.globalIndex = static_cast<std::uint32_t>(k);
    v.maskWidth = w.cam.width;
    v.maskHeight = w.cam.height;
    v.mask = b.masks[k - first];
    v.depthWidth = w.depthCam.width;
    v.depthHeight = w.depthCam.height;
    v.depth = b.depths[k - first];
    b.views.push_back(v);
  }
  return b;
}

}  // namespace

std::vector<VoteRow> runVoteBench(engine::Context& ctx, const std::vector<std::pair<std::size_t, std::size_t>>& sizes,
                                  bool withRef, VoteOrder order) {
  std::vector<VoteRow> rows;
  const std::uint32_t dummyTrack = 0;
  for (std::size_t si = 0; si < sizes.size(); ++si) {
    const auto [nPoints, nViews] = sizes[si];
    std::fprintf(stderr, "bench: project_vote %zu points x %zu views (%s order)\n", nPoints, nViews,
                 order == VoteOrder::Grid ? "grid" : "random");
    const World w = makeWorld(nPoints, nViews, order);
    // Views per batch: their masks must fit one storage binding (128 MiB on lavapipe: 32 views at 1920x1080).
    const std::size_t maskBytes = static_cast<std::size_t>(w.cam.width) * w.cam.height * 2;
    const std::size_t batch = std::clamp<std::size_t>(ctx.limits().maxStorageBufferRange / maskBytes, 1, 64);
    engine::ProjectVote gpu(ctx);
    gpu.setPoints(w.points, w.offsets, std::span<const std::uint32_t>(&dummyTrack, 1));
    std::vector<std::uint32_t> refCounts(withRef ? nPoints * iface::PV_COUNTS : 0, 0);
    VoteRow r;
    r.points = nPoints;
    r.views = nViews;
    r.order = order;
    for (std::size_t first = 0; first < nViews; first += batch) {
      const std::size_t last = std::min(nViews, first + batch);
      const BatchData b = makeBatch(w, first, last);  // generation is not timed
      const vote::Batch packed = vote::pack(b.views, {});
      // Every view against every point (the kernel's throughput; the pipeline culls first, vote/cull.h).
      std::vector<iface::VoteTask> tasks;
      for (std::uint32_t k = 0; k < b.views.size(); ++k)
        for (std::uint32_t a = 0; a < nPoints; a += 512)
          tasks.push_back({k, a, std::min<std::uint32_t>(512, static_cast<std::uint32_t>(nPoints) - a), 0});
      r.wallMs += timeNs([&] { gpu.addBatch(packed.records, packed.maskWords, packed.depths, tasks); }) / 1e6;
      if (withRef)
        r.refMs += timeNs([&] {
                     ref::projectVote(w.points, w.offsets, std::span<const std::uint32_t>(&dummyTrack, 1),
                                      packed.records, packed.maskWords, packed.depths, tasks, refCounts);
                   }) /
                   1e6;
      ++r.batches;
    }
    r.gpuMs = gpu.gpuNs() / 1e6;
    if (withRef)
      r.verified = gpu.counts() == refCounts;  // a wall of random points: boundary cases are measure-zero here
    rows.push_back(r);
  }
  return rows;
}

}  // namespace dm::bench
