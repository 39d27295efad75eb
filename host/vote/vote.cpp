#include "vote.h"

#include "core/classes.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace dm::vote {

using iface::ViewRecord;
static_assert(iface::PV_CLASSES == kClassCount, "project_vote counts one hit per class of the class table");

void VoteOptions::check() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("vote." + what); };
  if (!(depthTolAbs >= 0) || !std::isfinite(depthTolAbs)) fail("depth_tol_abs_mm must be >= 0 mm");
  if (!(depthTolRel >= 0) || !(depthTolRel < 1)) fail("depth_tol_rel must be in [0, 1)");
  if (!(tau1 > 0 && tau1 <= 1)) fail("tau1 must be in (0, 1]");
  if (!(tau2 > 0 && tau2 <= 1)) fail("tau2 must be in (0, 1]");
  if (minViews < 1) fail("min_views must be >= 1");
  if (unanimousViews == 1) fail("unanimous_views must be 0 (never) or >= 2: one view cannot agree with itself");
  if (batchBytes < 1) fail("batch bytes must be > 0");
  if (!(cullCellMm >= 0) || !std::isfinite(cullCellMm)) fail("cull_cell_mm must be >= 0 (0: automatic)");
  if (taskPoints < 1) fail("task_points must be >= 1");
}

Batch pack(std::span<const View> views, const VoteOptions& o) {
  Batch b;
  for (const View& v : views) {
    const std::string who = "view " + std::to_string(v.globalIndex);
    v.camera.check(who);
    if (v.maskWidth <= 0 || v.maskHeight <= 0 || v.mask.size() != static_cast<std::size_t>(v.maskWidth) * v.maskHeight)
      throw std::invalid_argument(who + ": mask has " + std::to_string(v.mask.size()) + " pixels, expected " +
                                  std::to_string(v.maskWidth) + "x" + std::to_string(v.maskHeight));
    if (v.depthWidth > 0 && v.depth.size() != static_cast<std::size_t>(v.depthWidth) * v.depthHeight)
      throw std::invalid_argument(who + ": depth has " + std::to_string(v.depth.size()) + " pixels, expected " +
                                  std::to_string(v.depthWidth) + "x" + std::to_string(v.depthHeight));
    ViewRecord r{};
    const auto& R = v.pose.R;
    const auto& t = v.pose.t;
    r.r0 = {float(R(0, 0)), float(R(0, 1)), float(R(0, 2)), float(t.x())};
    r.r1 = {float(R(1, 0)), float(R(1, 1)), float(R(1, 2)), float(t.y())};
    r.r2 = {float(R(2, 0)), float(R(2, 1)), float(R(2, 2)), float(t.z())};
    const auto& c = v.camera;
    r.intr = {float(c.fx), float(c.fy), float(c.cx), float(c.cy)};
    r.dist0 = {float(c.dist[0]), float(c.dist[1]), float(c.dist[2]), float(c.dist[3])};
    r.dist1 = {float(c.dist[4]), float(c.dist[5]), float(c.dist[6]), float(c.dist[7])};
    r.image_width = static_cast<std::uint32_t>(c.width);
    r.image_height = static_cast<std::uint32_t>(c.height);
    r.mask_width = static_cast<std::uint32_t>(v.maskWidth);
    r.mask_height = static_cast<std::uint32_t>(v.maskHeight);
    r.depth_width = static_cast<std::uint32_t>(v.depthWidth);
    r.depth_height = static_cast<std::uint32_t>(v.depthHeight);
    r.mask_offset = static_cast<std::uint32_t>(b.maskWords.size());
    r.depth_offset = static_cast<std::uint32_t>(b.depths.size());
    r.tol_abs = o.depthTolAbs;
    r.tol_rel = o.depthTolRel;
    r.global_index = v.globalIndex;
    // Rounded down, so the kernel never accepts a radius the culling (in double) excluded.
    const double r2 = c.maxRadius2();
    r.r2_max = static_cast<float>(r2);
    if (double(r.r2_max) > r2) r.r2_max = std::nextafter(r.r2_max, 0.0f);
    b.records.push_back(r);
    const std::size_t words = (v.mask.size() + 1) / 2;
    const std::size_t first = b.maskWords.size();
    b.maskWords.resize(first + words, 0);
    for (std::size_t k = 0; k < v.mask.size(); ++k)
      b.maskWords[first + k / 2] |= std::uint32_t(v.mask[k]) << (16 * (k & 1));
    b.depths.insert(b.depths.end(), v.depth.begin(), v.depth.end());
  }
  if (b.depths.empty()) b.depths.push_back(0);  // never an empty binding
  if (b.maskWords.empty()) b.maskWords.push_back(0);
  return b;
}

namespace {

std::vector<iface::vec4> sortedPoints(std::span<const iface::vec4> points, const PointGrid& g) {
  std::vector<iface::vec4> out(points.size());
  for (std::size_t k = 0; k < out.size(); ++k) out[k] = points[g.order()[k]];
  return out;
}

}  // namespace

Voter::Voter(Backend& backend, std::span<const iface::vec4> points, std::span<const std::uint32_t> offsets,
             std::span<const std::uint32_t> trackViews, const VoteOptions& o)
    : backend_(backend), options_(o), grid_(points, o.cullCellMm) {
  o.check();
  if (!offsets.empty() && offsets.size() != points.size() + 1)
    throw std::invalid_argument("vote: track offsets must have one entry more than points");
  const std::vector<iface::vec4> sorted = sortedPoints(points, grid_);
  std::vector<std::uint32_t> sOffsets, sTracks;
  if (!offsets.empty() && offsets.back() > 0) {  // the tracks in the sorted order
    if (offsets.back() > trackViews.size()) throw std::invalid_argument("vote: track offsets overrun the track views");
    tracked_ = true;
    sOffsets.push_back(0);
    for (std::uint32_t i : grid_.order()) {
      sTracks.insert(sTracks.end(), trackViews.begin() + offsets[i], trackViews.begin() + offsets[i + 1]);
      sOffsets.push_back(static_cast<std::uint32_t>(sTracks.size()));
    }
  }
  kernel_ = backend.vote(sorted, sOffsets, sTracks);
  stats_.cells = grid_.cells();
  stats_.cellMm = grid_.cellMm();
}

void Voter::add(std::span<const View> views) {
  // A batch's masks and its depths each go into one storage binding: at most the budget and the device's range.
  const std::uint64_t range = backend_.maxBindingBytes();
  const std::uint64_t cap = std::min<std::uint64_t>(options_.batchBytes, range);
  for (std::size_t first = 0; first < views.size();) {
    std::uint64_t maskBytes = 0, depthBytes = 0;
    std::size_t last = first;
    while (last < views.size()) {
      const std::uint64_t m = (views[last].mask.size() + 1) / 2 * 4, d = views[last].depth.size_bytes();
      if (m > range || d > range)
        throw std::invalid_argument("view " + std::to_string(views[last].globalIndex) + ": its " +
                                    (m > range ? "mask" : "depth map") + " of " + std::to_string(m > range ? m : d) +
                                    " bytes exceeds one storage binding (" + std::to_string(range) +
                                    " bytes on this device); vote on reduced-resolution masks and depth");
      if (last > first && (maskBytes + m > cap || depthBytes + d > cap)) break;
      maskBytes += m;
      depthBytes += d;
      ++last;
    }
    addBatch(views.subspan(first, last - first));
    first = last;
  }
}

void Voter::addBatch(std::span<const View> views) {
  const Batch b = pack(views, options_);
  std::vector<iface::VoteTask> tasks;
  const std::uint32_t n = static_cast<std::uint32_t>(grid_.order().size());
  for (std::uint32_t k = 0; k < views.size(); ++k) {
    const View& v = views[k];
    if (!options_.cull) {
      for (std::uint32_t a = 0; a < n; a += options_.taskPoints)
        tasks.push_back({k, a, std::min(options_.taskPoints, n - a), 0});
      stats_.viewSamples += n;
      continue;
    }
    std::optional<DepthTest> dt;
    if (!tracked_ && v.depthWidth > 0) {
      const auto range = depthRange(v.depth);
      if (!range) continue;  // no depth anywhere: no untracked point passes the depth test
      dt = DepthTest{range->first, range->second, options_.depthTolAbs, options_.depthTolRel};
    }
    stats_.viewSamples += grid_.cull(viewFrustum(v.camera, v.pose, v.camera.maxRadius2(), dt), k, options_.taskPoints, tasks);
  }
  kernel_->add(b.records, b.maskWords, b.depths, tasks);
  stats_.views += views.size();
  ++stats_.batches;
  stats_.kernelSeconds = kernel_->kernelSeconds();
}

std::vector<PointVotes> Voter::counts() {
  const std::vector<std::uint32_t> counts = kernel_->counts();
  std::vector<PointVotes> out(grid_.order().size());
  for (std::size_t k = 0; k < out.size(); ++k) {
    const std::uint32_t* c = &counts[k * iface::PV_COUNTS];
    PointVotes& p = out[grid_.order()[k]];
    p.observations = c[0];
    p.anyDefect = c[1];
    for (std::uint32_t q = 0; q < iface::PV_CLASSES; ++q) p.perClass[q] = c[2 + q];
  }
  return out;
}

std::vector<PointVotes> countVotes(Backend& backend, std::span<const iface::vec4> points,
                                   std::span<const std::uint32_t> trackOffsets, std::span<const std::uint32_t> trackViews,
                                   std::span<const View> views, const VoteOptions& options) {
  Voter voter(backend, points, trackOffsets, trackViews, options);
  voter.add(views);
  return voter.counts();
}

Labels twoStage(std::span<const PointVotes> votes, double tau1, double tau2, std::uint32_t minObservations) {
  Labels l;
  l.cls.assign(votes.size(), -1);
  l.vd.assign(votes.size(), 0);
  l.vc.assign(votes.size(), 0);
  for (std::size_t i = 0; i < votes.size(); ++i) {
    const PointVotes& v = votes[i];
    if (v.observations == 0) continue;
    const double J = v.observations;
    l.vd[i] = static_cast<float>(v.anyDefect / J);
    if (v.observations < minObservations) continue;  // too few views for a ratio to mean anything
    if (v.anyDefect / J < tau1) continue;           // stage 1: not a defect point
    int best = -1;
    for (int c = 0; c < static_cast<int>(iface::PV_CLASSES); ++c)
      if (v.perClass[c] / J >= tau2 && (best < 0 || v.perClass[c] > v.perClass[best])) best = c;
    if (best < 0) continue;  // stage 2: inconsistently classified
    l.cls[i] = best;
    l.vc[i] = static_cast<float>(v.perClass[best] / J);
  }
  return l;
}

}  // namespace dm::vote
