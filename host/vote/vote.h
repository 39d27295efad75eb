// Multi-view voting (paper 000 §2.4): views packed into project_vote batches, each view's work culled to the
// cells of points its frustum meets (cull.h), the kernel's counts kept on the run's backend, and the two
// stages: a point is a defect point when v_d = any-defect hits / |J| >= tau1, and gets class c when
// v_c = class-c hits / |J| >= tau2 (the largest such ratio, ties to the lower class); a defect point with no
// class reaching tau2 is dropped as inconsistently classified.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "core/backend.h"
#include "cull.h"
#include "geom/camera.h"
#include "geom/pose.h"
#include "iface/project_vote.h"

namespace dm::vote {

struct View {
  geom::Camera camera;  // full-resolution RGB camera
  geom::Pose pose;      // world -> camera
  std::uint32_t globalIndex = 0;
  int maskWidth = 0, maskHeight = 0;
  std::span<const std::uint16_t> mask;  // class bitmasks, maskWidth * maskHeight
  int depthWidth = 0, depthHeight = 0;  // 0: no depth map (frustum-only visibility for untracked points)
  std::span<const float> depth;         // aligned depth (mm, 0 = none)
};

struct VoteOptions {
  float depthTolAbs = 15;  // depth test: |z - d| <= depthTolAbs + depthTolRel * z (mm)
  float depthTolRel = 0.02f;
  double tau1 = 0.5, tau2 = 0.5;
  std::uint32_t minViews = 3;  // the pipeline's floor on |J| (twoStage's minObservations)
  // Points seen by fewer views than the floor but by at least this many are defect points where every one of
  // them detected them with one class, away from the vote's defect points (few_views.h); 0: never.
  std::uint32_t unanimousViews = 2;
  std::uint64_t batchBytes = 256ull << 20;  // masks (and, separately, depths) per batch at most; also capped by
                                            // the device's storage-buffer range
  double cullCellMm = 0;       // culling grid cell (mm); 0: about 1024 points per occupied cell
  std::uint32_t taskPoints = 512;  // points per kernel task (one work group's run)
  bool cull = true;            // false: every view tests every point (the unculled reference of the tests)
  bool regionClasses = true;   // area classes decided per region (region_classes.h), not per point
  bool regionPlurality = true; // ... and, where no class holds tau2 of a region's votes, by a clear lead
  // Throws std::invalid_argument naming the option (config names) when a value is out of range.
  void check() const;
};

struct Batch {
  std::vector<iface::ViewRecord> records;
  std::vector<std::uint32_t> maskWords;
  std::vector<float> depths;
};
// Packs views into one batch (throws std::invalid_argument naming the view when sizes disagree).
Batch pack(std::span<const View> views, const VoteOptions& options);

struct PointVotes {
  std::uint32_t observations = 0, anyDefect = 0;
  std::array<std::uint32_t, iface::PV_CLASSES> perClass{};
};

struct VoteStats {
  std::uint64_t views = 0, batches = 0;
  std::uint64_t viewSamples = 0;  // (point, view) pairs the kernel tested after culling
  double kernelSeconds = 0;       // device time (timestamps), 0 on the reference
  std::size_t cells = 0;
  double cellMm = 0;
};

// One voting pass over a point set: points (and tracks) go to the backend once, sorted into the culling grid;
// views are added in any number of calls (each split into batches that fit the bindings); the counts are read
// back once, in the points' own order.
class Voter {
 public:
  // Tracks: CSR offsets (points + 1) and ascending global view indices; empty offsets: no point is tracked.
  Voter(Backend& backend, std::span<const iface::vec4> points, std::span<const std::uint32_t> trackOffsets,
        std::span<const std::uint32_t> trackViews, const VoteOptions& options);
  void add(std::span<const View> views);
  std::vector<PointVotes> counts();
  const VoteStats& stats() const { return stats_; }

 private:
  void addBatch(std::span<const View> views);
  Backend& backend_;
  VoteOptions options_;
  PointGrid grid_;
  bool tracked_ = false;
  std::unique_ptr<VoteKernel> kernel_;
  VoteStats stats_;
};

// Every view at once (tests, selftest, bench).
std::vector<PointVotes> countVotes(Backend& backend, std::span<const iface::vec4> points,
                                   std::span<const std::uint32_t> trackOffsets,
                                   std::span<const std::uint32_t> trackViews, std::span<const View> views,
                                   const VoteOptions& options);

struct Labels {
  std::vector<int> cls;       // per point: class 0..8, or -1 (not a defect point, or inconsistently classified)
  std::vector<float> vd, vc;  // the ratios (vc of the chosen class; 0 where not observed)
};
// `minObservations`: a point seen in fewer views is not a defect point (paper 000 has no such floor: 1; with
// two views, one detection already makes v_d = 0.5 = tau1).
Labels twoStage(std::span<const PointVotes> votes, double tau1, double tau2, std::uint32_t minObservations = 1);

}  // namespace dm::vote
