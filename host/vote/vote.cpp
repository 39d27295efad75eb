#include "vote.h"

#include <memory>
#include <stdexcept>
#include <string>

#include "engine/context.h"
#include "engine/kernels/project_vote.h"
#include "kernels-ref/project_vote.h"

namespace dm::vote {

using iface::ViewRecord;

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

std::vector<PointVotes> countVotes(engine::Context* ctx, std::span<const iface::vec4> points,
                                   std::span<const std::uint32_t> offsetsIn, std::span<const std::uint32_t> trackViews,
                                   std::span<const View> views, const VoteOptions& o) {
  std::vector<std::uint32_t> noTracks;
  if (offsetsIn.empty()) noTracks.assign(points.size() + 1, 0);
  const std::span<const std::uint32_t> offsets =
      offsetsIn.empty() ? std::span<const std::uint32_t>(noTracks) : offsetsIn;
  if (offsets.size() != points.size() + 1)
    throw std::invalid_argument("vote: track offsets must have one entry more than points");
  const std::uint32_t dummyTrack = 0;
  const std::span<const std::uint32_t> tracks =
      trackViews.empty() ? std::span<const std::uint32_t>(&dummyTrack, 1) : trackViews;
  std::vector<std::uint32_t> counts(points.size() * iface::PV_COUNTS, 0);
  std::unique_ptr<engine::ProjectVote> gpu;
  if (ctx) {
    gpu = std::make_unique<engine::ProjectVote>(*ctx);
    gpu->setPoints(points, offsets, tracks);
  }
  // A batch's masks and its depths each go into one storage binding: at most the budget and the device's range.
  const std::uint64_t range = ctx ? ctx->limits().maxStorageBufferRange : UINT64_MAX;
  const std::uint64_t cap = std::min<std::uint64_t>(o.batchBytes, range);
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
    const Batch b = pack(views.subspan(first, last - first), o);
    if (gpu)
      gpu->addBatch(b.records, b.maskWords, b.depths);
    else
      ref::projectVote(points, offsets, tracks, b.records, b.maskWords, b.depths, counts);
    first = last;
  }
  if (gpu) counts = gpu->counts();
  std::vector<PointVotes> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::uint32_t* c = &counts[i * iface::PV_COUNTS];
    out[i].observations = c[0];
    out[i].anyDefect = c[1];
    for (std::uint32_t k = 0; k < iface::PV_CLASSES; ++k) out[i].perClass[k] = c[2 + k];
  }
  return out;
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
