// project_vote, GPU against the reference on a seeded scene with every awkward case: odd numbers of points and
// views, tracked and untracked points, points behind cameras, outside images, on the border pixels, holes in
// the depth, empty masks, masks and depths at reduced resolution, several batches.
// The culled work (each view only the cells its frustum meets) gives exactly the counts of the unculled work.
// Counts are integers: identical wherever the inputs decide them robustly. A projection within rounding of a
// pixel boundary (1e-4 px here), or a depth within 1e-3 mm of the tolerance, is decided by float rounding (GPU division
// is 2.5 ulp), so points with such a decision are left out and counted (they must be rare).
#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <cmath>
#include <random>

#include "core/backend.h"
#include "engine/context.h"
#include "engine/kernels/project_vote.h"
#include "support/gpu.h"
#include "vote/vote.h"

using namespace dm;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

struct Scene {
  std::vector<iface::vec4> points;
  std::vector<std::uint32_t> offsets, tracks;
  std::vector<vote::View> views;
  std::vector<std::vector<std::uint16_t>> masks;
  std::vector<std::vector<float>> depths;
};

// Views look at the wall z = 0 (world) from z = 500..700; depth maps hold the wall's true depth.
Scene makeScene(std::uint32_t seed, int nViews, int nPoints) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Scene s;
  s.masks.resize(nViews);
  s.depths.resize(nViews);
  for (int k = 0; k < nViews; ++k) {
    vote::View v;
    v.camera = geom::Camera::fromFov(97, 61, 70, 48);
    v.camera.dist = {0.05 * (u(rng) - 0.5), 0.02 * (u(rng) - 0.5), 0, 0, 0, 0, 0, 0};
    const Vector3d c(200 * (u(rng) - 0.5), 100 * (u(rng) - 0.5), 500 + 200 * u(rng));
    const Vector3d look = k == nViews - 1
                              ? Vector3d(0, 0, 1)
                              : Vector3d(0.2 * (u(rng) - 0.5), 0.2 * (u(rng) - 0.5), -1);  // last view looks away
    v.pose = geom::lookAt(c, look, Vector3d(0, 1, 0));
    v.globalIndex = static_cast<std::uint32_t>(10 + 3 * k);
    const bool half = k % 2 == 1;
    v.maskWidth = half ? 49 : 97;
    v.maskHeight = half ? 31 : 61;
    s.masks[k].assign(static_cast<std::size_t>(v.maskWidth) * v.maskHeight, 0);
    if (k != 2)  // view 2 has an empty mask
      for (auto& m : s.masks[k])
        if (u(rng) < 0.3) m = static_cast<std::uint16_t>((1u << (rng() % 9)) | (u(rng) < 0.1 ? 1u << (rng() % 9) : 0u));
    if (k != 3) {  // view 3 has no depth map
      const geom::Camera dc = v.camera.scaled(half ? 1.0 : 0.5);
      v.depthWidth = dc.width;
      v.depthHeight = dc.height;
      s.depths[k].assign(static_cast<std::size_t>(dc.width) * dc.height, 0);
      for (int y = 0; y < dc.height; ++y)
        for (int x = 0; x < dc.width; ++x) {
          if (u(rng) < 0.05) continue;  // hole
          const auto r = dc.unproject(Vector2d(x, y));
          const Vector3d dw = v.pose.R.transpose() * *r;
          const double t = -c.z() / dw.z();
          if (t > 0) s.depths[k][static_cast<std::size_t>(y) * dc.width + x] = static_cast<float>(t * r->z());
        }
      v.depth = s.depths[k];
    }
    v.mask = s.masks[k];
    s.views.push_back(v);
  }
  s.offsets.push_back(0);
  for (int i = 0; i < nPoints; ++i) {
    Vector3d p;
    const double kind = u(rng);
    if (kind < 0.7)
      p = Vector3d(800 * (u(rng) - 0.5), 500 * (u(rng) - 0.5), 0);  // on the wall
    else if (kind < 0.8)
      p = Vector3d(800 * (u(rng) - 0.5), 500 * (u(rng) - 0.5), 120);  // in front: fails the depth test
    else if (kind < 0.9)
      p = Vector3d(800 * (u(rng) - 0.5), 500 * (u(rng) - 0.5), 900);  // behind the cameras
    else {                                                            // on a border pixel centre of view 0
      const auto& v0 = s.views[0];
      const int col = (i % 2) ? 0 : v0.camera.width - 1;
      const auto r = v0.camera.unproject(Vector2d(col, 5 + i % 50));
      const Vector3d dw = v0.pose.R.transpose() * *r;
      p = v0.pose.center() + (-v0.pose.center().z() / dw.z()) * dw;
    }
    s.points.push_back({float(p.x()), float(p.y()), float(p.z()), 1});
    if (u(rng) < 0.3)  // tracked: a random ascending subset of the views
      for (const auto& v : s.views)
        if (u(rng) < 0.5) s.tracks.push_back(v.globalIndex);
    s.offsets.push_back(static_cast<std::uint32_t>(s.tracks.size()));
  }
  return s;
}

// Whether every decision for point i is far from a boundary (double precision).
bool robust(const Scene& s, std::size_t i, const vote::VoteOptions& o) {
  const Vector3d x(s.points[i].x, s.points[i].y, s.points[i].z);
  // Distance (in that image's pixels) from the projection to the nearest pixel boundary that decides
  // something: the boundaries between pixels and the image's edges, not lines outside it.
  constexpr double kMargin = 1e-4;  // float32 projection here errs by about 1e-5 px
  auto margin = [](double c, int full, int size) {
    const double t = (c + 0.5) * (double(size) / full);
    if (t < -0.5 || t > size + 0.5) return 1.0;
    return std::abs(t - std::round(t));
  };
  for (const auto& v : s.views) {
    const Vector3d q = v.pose.apply(x);
    if (std::abs(q.z()) < 1e-3) return false;
    const auto px = v.camera.project(q);
    if (!px) continue;
    if (margin(px->x(), v.camera.width, v.maskWidth) < kMargin ||
        margin(px->y(), v.camera.height, v.maskHeight) < kMargin)
      return false;
    if (v.depthWidth > 0) {
      if (margin(px->x(), v.camera.width, v.depthWidth) < kMargin ||
          margin(px->y(), v.camera.height, v.depthHeight) < kMargin)
        return false;
      const int du = static_cast<int>(std::floor((px->x() + 0.5) * v.depthWidth / v.camera.width));
      const int dv = static_cast<int>(std::floor((px->y() + 0.5) * v.depthHeight / v.camera.height));
      if (du >= 0 && dv >= 0 && du < v.depthWidth && dv < v.depthHeight) {
        const double d = v.depth[static_cast<std::size_t>(dv) * v.depthWidth + du];
        if (d > 0 && std::abs(std::abs(d - q.z()) - (o.depthTolAbs + o.depthTolRel * q.z())) < 1e-3) return false;
      }
    }
  }
  return true;
}

// GPU and reference counts agree at every point whose decisions are robust; returns the points left out.
template <class Counts>
int checkRobustPoints(const Scene& s, const vote::VoteOptions& o, const Counts& gpu, const Counts& ref) {
  int skipped = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (!robust(s, i, o)) {
      ++skipped;
      continue;
    }
    INFO("point " << i);
    CHECK(gpu[i].observations == ref[i].observations);
    CHECK(gpu[i].anyDefect == ref[i].anyDefect);
    CHECK(gpu[i].perClass == ref[i].perClass);
  }
  return skipped;
}

}  // namespace

TEST_CASE("project_vote: GPU counts equal the reference's in one batch or many", "[kernels][project_vote]") {
  auto dev = Backend::onDevice(test::gpu());
  auto refb = Backend::reference();
  const Scene s = makeScene(3, 7, 1001);
  vote::VoteOptions o;
  o.taskPoints = 37;  // tasks of odd lengths, many per cell
  const auto ref = vote::countVotes(*refb, s.points, s.offsets, s.tracks, s.views, o);
  const auto gpu = vote::countVotes(*dev, s.points, s.offsets, s.tracks, s.views, o);
  vote::VoteOptions small = o;
  small.batchBytes = 1;  // one view per batch
  const auto gpuBatched = vote::countVotes(*dev, s.points, s.offsets, s.tracks, s.views, small);
  vote::VoteOptions all = o;
  all.cull = false;
  const auto unculled = vote::countVotes(*refb, s.points, s.offsets, s.tracks, s.views, all);
  for (std::size_t i = 0; i < s.points.size(); ++i) {  // the culling is exact: no point differs
    INFO("point " << i);
    REQUIRE(unculled[i].observations == ref[i].observations);
    REQUIRE(unculled[i].perClass == ref[i].perClass);
    REQUIRE(unculled[i].anyDefect == ref[i].anyDefect);
  }
  int observedSomewhere = 0, occludedOnce = 0, defectHits = 0;
  const int skipped = checkRobustPoints(s, o, gpu, ref);
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    if (!robust(s, i, o)) continue;
    INFO("point " << i);
    CHECK(gpuBatched[i].observations == gpu[i].observations);
    CHECK(gpuBatched[i].perClass == gpu[i].perClass);
    observedSomewhere += ref[i].observations > 0;
    defectHits += ref[i].anyDefect > 0;
    occludedOnce += s.points[i].z == 120 && ref[i].observations == 0 && s.offsets[i + 1] == s.offsets[i];
  }
  INFO(skipped << " of " << s.points.size() << " points had a decision within rounding of a boundary");
  CHECK(skipped <= 15);
  CHECK(observedSomewhere > 500);  // the scene exercises the paths it claims to
  CHECK(defectHits > 200);
  CHECK(occludedOnce > 20);  // points in front of the wall fail the depth test where the views have depth
}

TEST_CASE("project_vote: consecutive tasks of a view are merged up to a size, nothing else", "[kernels][project_vote]") {
  using iface::VoteTask;
  const std::vector<VoteTask> tasks{{0, 0, 37, 0},  {0, 37, 37, 0}, {0, 74, 10, 0},  // one run of view 0
                                    {0, 90, 5, 0},                                   // a gap: a new task
                                    {1, 95, 5, 0},                                   // another view
                                    {1, 100, 0, 0},                                  // empty: dropped
                                    {1, 100, 200, 0},                                // longer than the cap: kept
                                    {1, 300, 30, 0}};
  const auto m = engine::mergeTasks(tasks, 80);
  REQUIRE(m.size() == 6);
  CHECK((m[0].view == 0 && m[0].first == 0 && m[0].count == 74));  // 74 + 10 would exceed 80
  CHECK((m[1].first == 74 && m[1].count == 10));
  CHECK((m[2].first == 90 && m[2].count == 5));
  CHECK((m[3].view == 1 && m[3].first == 95 && m[3].count == 5));
  CHECK((m[4].first == 100 && m[4].count == 200));
  CHECK((m[5].first == 300 && m[5].count == 30));
  std::uint64_t before = 0, after = 0;
  for (const auto& t : tasks) before += t.count;
  for (const auto& t : m) after += t.count;
  CHECK(before == after);
  CHECK(engine::mergedTaskPoints(1000) == 1);  // a small batch keeps its tasks for the GPU's many groups
  CHECK(engine::mergedTaskPoints(100000000) == 4096);
}

TEST_CASE("project_vote: merged tasks on the GPU count as the reference's unmerged ones", "[kernels][project_vote]") {
  auto dev = Backend::onDevice(test::gpu());
  auto refb = Backend::reference();
  const Scene s = makeScene(5, 7, 40000);  // enough view-samples that tasks of 37 points are merged
  vote::VoteOptions o;
  o.taskPoints = 37;
  const auto ref = vote::countVotes(*refb, s.points, s.offsets, s.tracks, s.views, o);
  const auto gpu = vote::countVotes(*dev, s.points, s.offsets, s.tracks, s.views, o);
  const int skipped = checkRobustPoints(s, o, gpu, ref);
  int observed = 0;
  for (const auto& c : ref) observed += c.observations > 0;
  CHECK(skipped <= 600);  // as the first test's 15 of 1001
  CHECK(observed > 20000);
}

TEST_CASE("project_vote: no views or no points or bad inputs", "[kernels][project_vote]") {
  auto dev = Backend::onDevice(test::gpu());
  const Scene s = makeScene(4, 3, 11);
  const auto none = vote::countVotes(*dev, s.points, s.offsets, s.tracks, {}, {});
  for (const auto& v : none) CHECK(v.observations == 0);
  CHECK(vote::countVotes(*dev, {}, {}, {}, s.views, {}).empty());
  std::vector<vote::View> bad = s.views;
  bad[1].maskWidth += 1;
  CHECK_THROWS_AS(vote::countVotes(*dev, s.points, s.offsets, s.tracks, bad, {}), std::invalid_argument);
  vote::VoteOptions zero;
  zero.taskPoints = 0;
  CHECK_THROWS_WITH(vote::countVotes(*dev, s.points, s.offsets, s.tracks, s.views, zero),
                    Catch::Matchers::ContainsSubstring("vote.task_points"));
}

TEST_CASE("project_vote: batches respect the device's storage-buffer range", "[kernels][project_vote]") {
  engine::ContextOptions o;
  // Masks of 11.8 kB (two per batch), full-resolution depths of 23.7 kB (one per batch), and the counts of 1501
  // points (66 kB) in three chunks of points, with tasks split at the chunk borders.
  o.maxBindingBytes = 30000;
  auto ctx = test::makeContext(o);
  auto dev = Backend::onDevice(*ctx);
  auto refb = Backend::reference();
  const Scene s = makeScene(6, 5, 1501);
  vote::VoteOptions vo;
  vo.taskPoints = 700;
  const auto ref = vote::countVotes(*refb, s.points, s.offsets, s.tracks, s.views, vo);
  const auto gpu = vote::countVotes(*dev, s.points, s.offsets, s.tracks, s.views, vo);
  int differing = 0;
  for (std::size_t i = 0; i < s.points.size(); ++i)
    differing += gpu[i].observations != ref[i].observations || gpu[i].perClass != ref[i].perClass;
  CHECK(differing <= 15);     // only boundary-rounding cases, as in the test above
  o.maxBindingBytes = 16000;  // a single depth map no longer fits: a clear error, not a failed dispatch
  auto tiny = test::makeContext(o);
  auto tinyBackend = Backend::onDevice(*tiny);
  CHECK_THROWS_WITH(vote::countVotes(*tinyBackend, s.points, s.offsets, s.tracks, s.views, {}),
                    Catch::Matchers::ContainsSubstring("exceeds one storage binding"));
}

TEST_CASE("project_vote: a lens model that folds back sees nothing beyond its monotonic range", "[kernels][project_vote]") {
  // k1 = -0.04 alone: r (1 - 0.04 r^2) peaks at r = 2.89 (71 degrees off axis) and returns to 0 at r = 5, so a
  // point 79 degrees off axis would land at the image centre.
  auto dev = Backend::onDevice(test::gpu());
  auto refb = Backend::reference();
  vote::View v;
  v.camera = geom::Camera::fromFov(64, 48, 60, 45);
  v.camera.dist = {-0.04, 0, 0, 0, 0, 0, 0, 0};
  REQUIRE(std::abs(v.camera.maxRadius2() - 1.0 / 0.12) < 0.02);
  v.pose = geom::Pose{};
  std::vector<std::uint16_t> mask(64 * 48, 1);
  v.maskWidth = 64;
  v.maskHeight = 48;
  v.mask = mask;
  const std::vector<iface::vec4> pts = {{0, 0, 500, 1}, {2500, 0, 500, 1}, {2000, 0, 500, 1}};  // r = 0, 5, 4
  REQUIRE(v.camera.inside(*v.camera.project({2500, 0, 500})));  // the fold: far off axis, yet "inside"
  const std::vector<vote::View> views = {v};
  for (Backend* b : {dev.get(), refb.get()}) {
    const auto c = vote::countVotes(*b, pts, {}, {}, views, {});
    CHECK(c[0].observations == 1);
    CHECK(c[1].observations == 0);
    CHECK(c[2].observations == 0);
  }
}
