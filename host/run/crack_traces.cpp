#include "crack_traces.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "cluster/union_find.h"
#include "core/classes.h"
#include "progress.h"
#include "quantify/crack_network.h"

namespace dm::run {

using quantify::InstancePoints;
using quantify::ViewHits;

quantify::CrackTrace newTrace(const FrameSet& frames, const Reconstruction& recon, const cluster::Instance& ci,
                              const std::vector<ViewHits>& hits, double minCellMm) {
  Eigen::Vector3d toward = Eigen::Vector3d::Zero();
  std::vector<double> footprint;
  for (const auto& h : hits) {
    toward += (recon.poses[h.frame]->center() - ci.centroid).normalized();
    footprint.push_back(h.distanceMm / frames.camera.fx);
  }
  double cell = minCellMm;
  if (!footprint.empty()) {
    std::nth_element(footprint.begin(), footprint.begin() + footprint.size() / 2, footprint.end());
    cell = std::max(cell, footprint[footprint.size() / 2]);
  }
  return quantify::CrackTrace(quantify::tracePlane(ci.centroid, ci.axes, ci.extent, toward), cell, isLineClass(ci.cls));
}

void layFrame(const FrameSet& frames, int frame, const geom::Pose& pose, const FrameProduct& p,
              const std::vector<InstancePoints>& seeds, const std::vector<int>& present, const std::vector<int>& add,
              std::vector<std::optional<quantify::CrackTrace>>& traces) {
  std::map<int, std::vector<int>> byClass;
  for (int i : present) byClass[seeds[i].cls].push_back(i);
  cv::Mat blocks;
  for (const auto& [cls, members] : byClass) {
    if (std::none_of(members.begin(), members.end(), [&](int i) { return std::binary_search(add.begin(), add.end(), i); }))
      continue;  // nothing of this class to lay here
    std::vector<const InstancePoints*> ptrs;
    for (int i : members) ptrs.push_back(&seeds[i]);
    const auto regions = quantify::wholeRegions(ptrs, frames.camera, pose, p.classes, quantify::classComponents(p.classes, cls));
    // What a crack's free ends are tested against (CrackTrace::seesPast), once for the frame.
    if (isLineClass(cls) && blocks.empty()) blocks = quantify::CrackTrace::defectBlocks(p.classes, frames.camera);
#pragma omp parallel for schedule(dynamic, 1)
    for (std::size_t k = 0; k < members.size(); ++k)
      if (regions[k].pixels > 0 && std::binary_search(add.begin(), add.end(), members[k]))
        traces[members[k]]->addView(frame, regions[k].mask, p.depth, frames.rays, frames.camera, pose,
                                    isLineClass(cls) ? blocks : cv::Mat());
  }
}

namespace {

// Every crack's trace on its surface, fused over every view that detected it (crack_trace.h): its plane from its
// points and the cameras that see it, its cells about a pixel's footprint there.
struct Traces {
  std::vector<std::optional<quantify::CrackTrace>> byInstance;
  std::map<int, std::vector<int>> byFrame;  // frame -> the cracks detected there
};
Traces startTraces(const FrameSet& frames, const Reconstruction& recon, const cluster::ClusterResult& clusters,
                   const std::vector<std::vector<ViewHits>>& hits) {
  Traces t;
  t.byInstance.resize(hits.size());
  for (std::size_t i = 0; i < hits.size(); ++i) {
    if (!isLineClass(clusters.instances[i].cls) || hits[i].empty()) continue;
    for (const auto& h : hits[i]) t.byFrame[h.frame].push_back(static_cast<int>(i));
    // Cells of a pixel's footprint, but not under 0.5 mm: finer adds nothing to a length and costs time at 4K.
    t.byInstance[i].emplace(newTrace(frames, recon, clusters.instances[i], hits[i], 0.5));
  }
  return t;
}

// Cells two cracks' traces both claim go to the one whose views have them more (then the larger share of the views
// that see them): in a crack network drawn as one mask, a view that sees only one crack's points gives it the
// whole network, and the views that see the other's points take their part back.
void settleSharedCells(Traces& t) {
  constexpr double kVoxelMm = 2;
  auto voxel = [](const Eigen::Vector3d& w) {
    const auto q = [](double x) { return static_cast<std::int64_t>(std::floor(x / kVoxelMm)) & 0x1FFFFF; };
    return (q(w.x()) << 42) | (q(w.y()) << 21) | q(w.z());
  };
  struct Claim {
    int trace = -1, hits = 0;
    double share = 0;
  };
  std::vector<std::vector<quantify::TraceCell>> cells(t.byInstance.size());
  std::unordered_map<std::int64_t, std::vector<Claim>> claims;
  for (std::size_t i = 0; i < t.byInstance.size(); ++i) {
    if (!t.byInstance[i]) continue;
    cells[i] = t.byInstance[i]->keptCells(0.5);
    for (const auto& c : cells[i]) {
      auto& v = claims[voxel(c.world)];
      const double share = static_cast<double>(c.hits) / std::max(1, c.seen);
      if (v.empty() || v.back().trace != static_cast<int>(i)) v.push_back({static_cast<int>(i), 0, 0});
      v.back().hits = std::max(v.back().hits, c.hits), v.back().share = std::max(v.back().share, share);
    }
  }
  for (std::size_t i = 0; i < cells.size(); ++i) {
    std::vector<std::int64_t> lost;
    for (const auto& c : cells[i]) {
      const auto& v = claims.at(voxel(c.world));
      if (v.size() < 2) continue;
      const auto best = std::max_element(v.begin(), v.end(), [](const Claim& a, const Claim& b) {
        if (a.hits != b.hits) return a.hits < b.hits;
        if (a.share != b.share) return a.share < b.share;
        return a.trace > b.trace;
      });
      if (best->trace != static_cast<int>(i)) lost.push_back(c.key);
    }
    if (!lost.empty()) t.byInstance[i]->exclude(std::move(lost));
  }
}

// The views that detected a crack where its points are not (the vote keeps a point only where half the views that
// see it detected it, so a long crack's points stop short): its trace so far looked for in every view that has
// not added a part, and each view whose crack mask holds enough of it adds its own, its components split between
// every crack seen there by their points and traces.
void growTraces(const FrameSet& frames, const Reconstruction& recon, const std::vector<InstancePoints>& inst, Traces& t) {
  std::vector<InstancePoints> seeds(t.byInstance.size());
  std::vector<std::size_t> traceFrom(t.byInstance.size(), 0);  // where the trace's points start among the seeds
  std::vector<std::vector<Eigen::Vector3f>> probes(t.byInstance.size());  // a few hundred, for the frustum test
  for (std::size_t i = 0; i < t.byInstance.size(); ++i) {
    if (!t.byInstance[i]) continue;
    seeds[i].cls = inst[i].cls;
    seeds[i].points = inst[i].points;
    traceFrom[i] = seeds[i].points.size();
    const auto tp = t.byInstance[i]->keptPoints(0.5, 2);
    seeds[i].points.insert(seeds[i].points.end(), tp.begin(), tp.end());
    for (std::size_t k = traceFrom[i]; k < seeds[i].points.size(); k += std::max<std::size_t>(1, tp.size() / 300))
      probes[i].push_back(seeds[i].points[k]);
  }
  for (int frame : recon.used()) {
    const geom::Pose& pose = *recon.poses[frame];
    std::vector<int> candidates;
    for (std::size_t i = 0; i < t.byInstance.size(); ++i) {
      if (!t.byInstance[i] || t.byInstance[i]->hasFrame(frame)) continue;
      for (const auto& q : probes[i]) {
        const Eigen::Vector3d pc = pose.apply(q.cast<double>());
        const auto px = pc.z() > 0 ? frames.camera.project(pc) : std::nullopt;
        if (px && frames.camera.inside(*px)) {
          candidates.push_back(static_cast<int>(i));
          break;
        }
      }
    }
    if (candidates.empty()) continue;
    const FrameProduct p = frames.load(frame, kClasses | kDepth);
    std::vector<std::vector<ViewHits>> h;
    quantify::addViewHits(seeds, frames.camera, pose, p.classes, frame, h);
    std::vector<int> present, added;  // ascending
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      if (h[i].empty()) continue;
      const bool candidate = std::find(candidates.begin(), candidates.end(), static_cast<int>(i)) != candidates.end();
      if (candidate && h[i].front().hits < std::max<double>(20, 0.01 * (seeds[i].points.size() - traceFrom[i]))) continue;
      present.push_back(static_cast<int>(i));
      if (candidate) added.push_back(static_cast<int>(i));
    }
    if (!added.empty()) layFrame(frames, frame, pose, p, seeds, present, added, t.byInstance);
  }
}

// The traces that touch (kept cells in neighbouring 3 mm voxels) on one surface (planes within 30 degrees): the
// networks a crack and its branches, a crossing or a T make, to be measured together; each network's members by
// their kept cells, most first.
std::vector<std::vector<int>> networks(const Traces& t, const std::vector<std::vector<quantify::TraceCell>>& kept) {
  constexpr double kVoxelMm = 3;
  const int n = static_cast<int>(t.byInstance.size());
  struct Voxel {
    Eigen::Vector3i at;
    std::vector<int> traces;
  };
  auto pack = [](const Eigen::Vector3i& q) {
    return (static_cast<std::int64_t>(q.x() & 0x1FFFFF) << 42) | (static_cast<std::int64_t>(q.y() & 0x1FFFFF) << 21) |
           static_cast<std::int64_t>(q.z() & 0x1FFFFF);
  };
  std::unordered_map<std::int64_t, Voxel> voxels;
  std::vector<int> cells(n, 0);
  for (int i = 0; i < n; ++i) {
    if (!t.byInstance[i]) continue;
    for (const auto& c : kept[i]) {
      const Eigen::Vector3i q = (c.world / kVoxelMm).array().floor().cast<int>();
      auto& v = voxels[pack(q)];
      v.at = q;
      if (v.traces.empty() || v.traces.back() != i) v.traces.push_back(i);
      ++cells[i];
    }
  }
  cluster::UnionFind uf(n);
  auto onePlane = [&](int a, int b) {
    return std::abs(t.byInstance[a]->plane().normal.dot(t.byInstance[b]->plane().normal)) >= std::cos(30 * M_PI / 180);
  };
  for (const auto& [key, v] : voxels)
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = voxels.find(pack(v.at + Eigen::Vector3i(dx, dy, dz)));
          if (it == voxels.end()) continue;
          for (int a : v.traces)
            for (int b : it->second.traces)
              if (a != b && uf.find(a) != uf.find(b) && onePlane(a, b)) uf.unite(a, b);
        }
  std::map<int, std::vector<int>> byRoot;
  for (int i = 0; i < n; ++i)
    if (t.byInstance[i]) byRoot[uf.find(i)].push_back(i);
  std::vector<std::vector<int>> out;
  for (auto& [root, members] : byRoot) {
    std::stable_sort(members.begin(), members.end(), [&](int a, int b) { return cells[a] > cells[b]; });
    out.push_back(std::move(members));
  }
  return out;
}

}  // namespace

// Every crack's trace (crack_trace.h): laid from the views that detected its points, the cells two claim
// settled, grown into the views that detected it beyond its points, settled again; the touching traces measured
// together as one network's strokes.
CrackTraces crackTraces(const FrameSet& frames, const Reconstruction& recon, const cluster::ClusterResult& clusters,
                        const std::vector<InstancePoints>& inst, const std::vector<std::vector<ViewHits>>& hits,
                        double minLengthMm) {
  Traces traces = startTraces(frames, recon, clusters, hits);
  {
    Progress bar("trace", traces.byFrame.size());
    for (const auto& [frame, cracks] : traces.byFrame) {
      const FrameProduct p = frames.load(frame, kClasses | kDepth);
      layFrame(frames, frame, *recon.poses[frame], p, inst, cracks, cracks, traces.byInstance);
      bar.tick();
    }
  }
  settleSharedCells(traces);
  growTraces(frames, recon, inst, traces);
  settleSharedCells(traces);
  CrackTraces out;
  out.lengths.resize(inst.size());
  out.partOf.assign(inst.size(), -1);
  std::vector<std::vector<quantify::TraceCell>> kept(inst.size());  // found once, for the networks and their measure
  for (std::size_t i = 0; i < inst.size(); ++i)
    if (traces.byInstance[i]) kept[i] = traces.byInstance[i]->keptCells(0.5);
  for (const auto& net : networks(traces, kept)) {
    std::vector<quantify::NetworkMember> members;
    for (int i : net) members.push_back({&*traces.byInstance[i], &inst[i].points, &kept[i]});
    auto measured = quantify::measureNetwork(members);
    // A network too large for one raster (quantify::measureNetwork refuses past 64 M cells): each trace alone.
    if (net.size() > 1 && std::all_of(measured.lengths.begin(), measured.lengths.end(), [](const auto& l) { return l.length == 0; }))
      for (std::size_t k = 0; k < net.size(); ++k) measured.lengths[k] = members[k].trace->measure(0.5, inst[net[k]].points);
    for (std::size_t k = 0; k < net.size(); ++k) {
      out.lengths[net[k]] = measured.lengths[k];
      if (measured.partOf[k] >= 0) out.partOf[net[k]] = net[measured.partOf[k]];
    }
    for (const auto& sp : measured.splits)
      if (sp.joins >= 0 && !sp.points.empty()) {
        spdlog::info("quantify: crack {} holds {} points along crack {}'s stroke, beside the branch it was measured for: they join it",
                     clusters.instances[net[sp.member]].id, sp.points.size(), clusters.instances[net[sp.joins]].id);
        out.splits.push_back({net[sp.member], sp.points, sp.length, net[sp.joins]});
      } else if (sp.joins < 0 && sp.length.length >= minLengthMm && !sp.points.empty()) {
        spdlog::info("quantify: crack {} holds another crack its points lie along ({:.0f} mm, {} points): split off",
                     clusters.instances[net[sp.member]].id, sp.length.length, sp.points.size());
        out.splits.push_back({net[sp.member], sp.points, sp.length});
      }
  }
  return out;
}

// Cracks measured in pieces joined (issue 16: the vote leaves gaps where fewer than half the views detected a
// crack, and its pieces' traces meet there): instances of one class whose traces join, grouped transitively; each
// group one instance with the joined trace. `groups` stays empty when nothing joins.
Joined joinPieces(const cluster::ClusterResult& clusters, const CrackTraces& traced) {
  const auto& traces = traced.lengths;
  const int n = static_cast<int>(traces.size());
  cluster::UnionFind uf(n);
  bool any = false;
  for (int a = 0; a < n; ++a)
    if (const int b = traced.partOf[a]; b >= 0 && uf.find(a) != uf.find(b)) {
      uf.unite(a, b);
      any = true;
    }
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (traces[a] && traces[b] && clusters.instances[a].cls == clusters.instances[b].cls && traces[a]->length > 0 &&
          traces[b]->length > 0 && quantify::tracesJoin(*traces[a], *traces[b]) && uf.find(a) != uf.find(b)) {
        uf.unite(a, b);
        any = true;
      }
  Joined j;
  if (!any) return j;
  j.groups = uf.groups();
  for (const auto& g : j.groups) {
    // Pieces given no stroke of their own (their points lie along another's) add nothing to the length.
    std::vector<const quantify::TraceLength*> pieces;
    for (int k : g)
      if (traces[k] && traces[k]->length > 0) pieces.push_back(&*traces[k]);
    if (g.size() == 1 || pieces.size() < 2) {
      j.traces.push_back(pieces.empty() ? std::optional<quantify::TraceLength>{} : *pieces.front());
    } else {
      j.traces.push_back(quantify::joinTraces(pieces));
    }
    if (g.size() == 1) continue;
    std::string ids;
    for (int k : g) ids += (ids.empty() ? "" : ", ") + std::to_string(clusters.instances[k].id);
    spdlog::info("quantify: crack pieces {} joined (their traces meet, or their points lie along one stroke): {:.0f} mm", ids,
                 j.traces.back() ? j.traces.back()->length : 0.0);
  }
  return j;
}

}  // namespace dm::run
