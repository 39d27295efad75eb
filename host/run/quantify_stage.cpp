#include "quantify_stage.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <mutex>
#include <optional>

#include "core/classes.h"

#include "area_traces.h"
#include "crack_traces.h"
#include "defect_records.h"
#include "measure_view.h"
#include "progress.h"
#include "quantify/area_pieces.h"
#include "quantify/robust_stats.h"

namespace dm::run {

namespace {

using quantify::InstancePoints;
using quantify::ViewHits;

std::vector<InstancePoints> instancePoints(const cluster::ClusterResult& clusters, const Cloud& cloud) {
  std::vector<InstancePoints> inst(clusters.instances.size());
  for (std::size_t i = 0; i < inst.size(); ++i) {
    inst[i].cls = clusters.instances[i].cls;
    for (auto p : clusters.instances[i].points) inst[i].points.push_back(cloud.cloud.points[p]);
  }
  return inst;
}

// Per instance, the views its points land in its class's mask in (the class rasters streamed once).
std::vector<std::vector<ViewHits>> viewHits(const FrameSet& frames, const Reconstruction& recon,
                                            const std::vector<InstancePoints>& inst) {
  std::vector<std::vector<ViewHits>> hits(inst.size());
  const auto used = recon.used();
  Progress bar("views", used.size());
  for (int i : used) {
    const FrameProduct p = frames.load(i, kClasses);
    quantify::addViewHits(inst, frames.camera, *recon.poses[i], p.classes, i, hits);
    bar.tick();
  }
  return hits;
}

struct Measurements {
  std::vector<std::map<int, quantify::MeasuredView>> byInstance;       // instance -> frame -> view
  std::vector<std::map<int, quantify::CrackMeasurement>> cracks;       // instance -> frame -> its profiles
  std::map<int, std::vector<unsigned char>> crops;
  std::vector<std::map<int, ViewMargin>> margins;  // instance -> frame -> the area view's mask margin
};

// Everything measured in one frame: its product loaded once, ownership per class, the defects in parallel.
void measureFrame(const RunContext& ctx, const FrameSet& frames, const Reconstruction& recon, int frame, FrameProduct& p,
                  const std::vector<std::pair<int, ViewHits>>& list, const std::vector<InstancePoints>& inst,
                  const std::vector<std::vector<ViewHits>>& chosen, const cluster::ClusterResult& clusters,
                  const quantify::CrackOptions& crackOptions, Measurements& out) {
  const scale::AlignedFrame al = frames.maps(p);
  const geom::Pose& pose = *recon.poses[frame];
  // Per class, which of the instances measured here owns each pixel (nearest projected point).
  std::map<int, std::vector<const InstancePoints*>> byClass;
  std::vector<int> ownerIndex(list.size());
  for (std::size_t k = 0; k < list.size(); ++k) {
    auto& v = byClass[inst[list[k].first].cls];
    ownerIndex[k] = static_cast<int>(v.size());
    v.push_back(&inst[list[k].first]);
  }
  // One defect of a class in the view owns every pixel its class's regions have: no map needed.
  std::map<int, cv::Mat> owners, components;
  for (const auto& [cls, members] : byClass) {
    if (members.size() > 1) owners[cls] = quantify::ownership(members, frames.camera, pose);
    components[cls] = quantify::classComponents(p.classes, cls);
  }
  std::vector<ViewResult> results(list.size());
  std::exception_ptr failure;
  std::mutex failureLock;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t k = 0; k < list.size(); ++k) {
    try {
      const auto& [i, h] = list[k];
      const int cls = inst[i].cls;
      const ViewImage vi{frame, frames.imageNames.at(frame), &p.image, &p.classes, &al, frames.camera, pose, frames.rays,
                         owners.count(cls) ? &owners.at(cls) : nullptr, &components.at(cls)};
      results[k] = measureInView(ctx.backend, inst[i], ownerIndex[k], h, vi, ctx.config.densifyOptions.voxelMm,
                                 crackOptions, ctx.config.refine, !chosen[i].empty() && chosen[i].front().frame == frame);
    } catch (...) {
      std::lock_guard lock(failureLock);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  for (std::size_t k = 0; k < list.size(); ++k) {
    const int i = list[k].first;
    if (!results[k].view) continue;
    if (!results[k].crop.empty()) out.crops[clusters.instances[i].id] = std::move(results[k].crop);
    out.byInstance[i][frame] = std::move(*results[k].view);
    if (results[k].margin) out.margins[i][frame] = std::move(*results[k].margin);
    if (results[k].crack) out.cracks[i][frame] = std::move(*results[k].crack);
  }
}

// The run's mask margin from the area views the image checked, and the views it could not check measured on their
// masks eroded (or dilated) by it (mask_margin.h): their areas scaled by the pixels the moved outline holds over
// the mask's, their uncertainty the margin's spread all round the outline in place of the band a model errs by;
// their extents (length and width along the region's axes) less the margin either side. Without a margin, the band
// a model's outline errs by goes into their areas' uncertainty instead.
quantify::MaskMargin applyMaskMargin(const cluster::ClusterResult& clusters, Measurements& m) {
  std::vector<quantify::MarginSample> samples;
  for (std::size_t i = 0; i < m.margins.size(); ++i)
    for (const auto& [frame, g] : m.margins[i])
      if (g.offsetPx) samples.push_back({clusters.instances[i].id, *g.offsetPx});
  const quantify::MaskMargin margin = quantify::calibrateMargin(samples);
  int applied = 0;
  for (std::size_t i = 0; i < m.margins.size(); ++i)
    for (const auto& [frame, g] : m.margins[i]) {
      if (!g.profile) continue;
      quantify::MeasuredView& v = m.byInstance[i].at(frame);
      if (!margin.calibrated) {
        for (auto& x : v.values)
          if (x.unit == "mm2") x.uncertainty = std::hypot(x.uncertainty, g.bandMm2);
        continue;
      }
      const double n = g.profile->pixels();
      const double ratio = g.profile->pixelsAt(margin.px) / n;
      const double spread = 0.5 * (g.profile->pixelsAt(margin.px - 1.96 * margin.spreadPx) -
                                   g.profile->pixelsAt(margin.px + 1.96 * margin.spreadPx)) / n;
      const quantify::Value* size = quantify::findValue(v.values, "pixel_size_mm");
      const double pixelMm = size ? size->value : 0;
      for (auto& x : v.values) {
        if (x.unit == "mm2") {
          x.uncertainty = std::hypot(x.uncertainty * ratio, spread * x.value);
          x.value *= ratio;
        } else if (x.key == "length_mm" || x.key == "width_mm") {
          // The extent along the region's axes: the margin on either side (at the region's mean pixel size).
          x.value = std::max(0.0, x.value - 2 * margin.px * pixelMm);
          x.uncertainty = std::hypot(x.uncertainty, 2 * 1.96 * margin.spreadPx * pixelMm);
        }
      }
      v.marginPx = margin.px;
      // The region measured: the mask moved by the margin (what an area trace keeps of this view's mask, too).
      v.regionPixels = static_cast<int>(std::lround(g.profile->pixelsAt(margin.px)));
      ++applied;
    }
  if (margin.calibrated)
    spdlog::info("quantify: the masks' margin {:.2f} +- {:.2f} px from {} checked views of {} defects, applied to {} "
                 "views the image could not check", margin.px, margin.spreadPx, margin.views, margin.defects, applied);
  else
    spdlog::info("quantify: the masks' margin not measured ({} checked views of {} defects; at least {} of {} needed)",
                 margin.views, margin.defects, quantify::MaskMargin::kMinViews, quantify::MaskMargin::kMinDefects);
  return margin;
}

// Every crack's width, fused over the views it was measured in, after calibrating the run on all of them.
struct Widths {
  quantify::WidthCalibration calibration;
  std::vector<std::optional<quantify::FusedWidth>> fused;
};
Widths crackWidths(const Reconstruction& recon, const Measurements& m, const quantify::CrackOptions& o) {
  std::vector<std::vector<quantify::CrackView>> views(m.cracks.size());
  for (std::size_t i = 0; i < m.cracks.size(); ++i)
    for (const auto& [frame, cm] : m.cracks[i]) views[i].push_back({frame, *recon.poses[frame], &cm});
  Widths w;
  w.calibration = quantify::calibrateWidths(views, o);
  w.fused.resize(views.size());
  for (std::size_t i = 0; i < views.size(); ++i)
    if (!views[i].empty()) w.fused[i] = quantify::fuseWidth(views[i], w.calibration.cracks[i], w.calibration, o);
  const auto cracks = std::count_if(views.begin(), views.end(), [](const auto& v) { return !v.empty(); });
  spdlog::info("quantify: crack profiles' blur {:.2f} px; {} of {} cracks show their contrast", w.calibration.blurPx,
               w.calibration.cracksWithContrast, cracks);
  return w;
}

// The area defects no measured view holds whole (defect_records.h: wholeViews), fused over every view that detected
// them (area_traces.h).
std::vector<std::optional<AreaTrace>> cutAreaTraces(const FrameSet& frames, const Reconstruction& recon,
                                                    const cluster::ClusterResult& clusters,
                                                    const std::vector<InstancePoints>& inst,
                                                    const std::vector<std::vector<ViewHits>>& hits, const Measurements& m) {
  std::vector<std::optional<AreaWanted>> wanted(inst.size());
  for (std::size_t i = 0; i < inst.size(); ++i) {
    if (isLineClass(inst[i].cls) || m.byInstance[i].empty()) continue;
    std::vector<quantify::MeasuredView> views;
    AreaWanted w;
    std::vector<double> keep;
    for (const auto& [frame, v] : m.byInstance[i]) {
      views.push_back(v);
      for (const auto& x : v.values)
        if (x.key == "area_mm2") w.sizeMm2 = std::max(w.sizeMm2, x.value);
      if (v.maskPixels > 0) keep.push_back(static_cast<double>(v.regionPixels) / v.maskPixels);
    }
    if (!keep.empty()) w.keep = quantify::median(keep);
    if (wholeViews(inst[i].cls, views).empty()) wanted[i] = w;
  }
  return areaTraces(frames, recon, clusters, inst, hits, wanted);
}

// The views of instances joined into `groups`: per frame, the members' hits summed, their distance weighted by hits.
std::vector<std::vector<ViewHits>> joinHits(const std::vector<std::vector<int>>& groups,
                                            const std::vector<std::vector<ViewHits>>& hits) {
  std::vector<std::vector<ViewHits>> out;
  for (const auto& g : groups) {
    std::map<int, ViewHits> byFrame;
    for (int k : g)
      for (const auto& h : hits[k]) {
        auto& v = byFrame.try_emplace(h.frame, ViewHits{h.frame, 0, 0}).first->second;
        v.distanceMm = (v.distanceMm * v.hits + h.distanceMm * h.hits) / (v.hits + h.hits);
        v.hits += h.hits;
      }
    out.emplace_back();
    for (const auto& [f, h] : byFrame) out.back().push_back(h);
  }
  return out;
}

// The cracks regrouped by their traces (crack_traces.h): other cracks an instance holds split off, pieces of one
// crack joined; `clusters`, `inst` and `hits` follow the new instances. Per instance, its trace's length.
std::vector<std::optional<quantify::TraceLength>> regroupByTraces(const FrameSet& frames, const Reconstruction& recon,
                                                                  const Cloud& cloud, double minLengthMm,
                                                                  cluster::ClusterResult& clusters,
                                                                  std::vector<InstancePoints>& inst,
                                                                  std::vector<std::vector<ViewHits>>& hits) {
  CrackTraces traced = crackTraces(frames, recon, clusters, inst, hits, minLengthMm);
  if (!traced.splits.empty()) {
    std::vector<std::pair<int, std::vector<std::size_t>>> parts;
    for (const auto& sp : traced.splits) {
      parts.emplace_back(sp.instance, sp.points);
      traced.lengths.push_back(sp.length);
      traced.partOf.push_back(sp.joins);
    }
    clusters = cluster::splitInstances(clusters, cloud.cloud.points, parts);
    inst = instancePoints(clusters, cloud);
    hits = viewHits(frames, recon, inst);
  }
  auto traces = traced.lengths;
  if (Joined j = joinPieces(clusters, traced); !j.groups.empty()) {
    clusters = cluster::joinInstances(clusters, cloud.cloud.points, j.groups);
    hits = joinHits(j.groups, hits);
    traces = std::move(j.traces);
    inst = instancePoints(clusters, cloud);
  }
  return traces;
}

// The pieces of one area defect joined (quantify/area_pieces.h): per frame where two instances of an area class are
// each detected with most of their points, the mask component each lies in; `clusters`, `inst`, `hits` and
// `traces` follow the new instances.
void joinAreaPieces(const FrameSet& frames, const Reconstruction& recon, const Cloud& cloud,
                    cluster::ClusterResult& clusters, std::vector<InstancePoints>& inst,
                    std::vector<std::vector<ViewHits>>& hits,
                    std::vector<std::optional<quantify::TraceLength>>& traces) {
  constexpr double kDetectedShare = 0.5;  // of an instance's points on one component of its class's mask
  std::map<int, std::map<int, std::vector<int>>> byFrame;  // frame -> class -> the instances detected there
  for (std::size_t i = 0; i < inst.size(); ++i) {
    if (isLineClass(inst[i].cls)) continue;
    for (const auto& h : hits[i])
      if (h.hits >= kDetectedShare * static_cast<double>(inst[i].points.size()))
        byFrame[h.frame][inst[i].cls].push_back(static_cast<int>(i));
  }
  quantify::AreaPieces pieces(inst.size());
  for (const auto& [frame, classes] : byFrame) {
    if (std::none_of(classes.begin(), classes.end(), [](const auto& c) { return c.second.size() > 1; })) continue;
    const FrameProduct p = frames.load(frame, kClasses);
    for (const auto& [cls, members] : classes) {
      if (members.size() < 2) continue;
      std::vector<const InstancePoints*> ptrs;
      for (int i : members) ptrs.push_back(&inst[i]);
      const cv::Mat labels = quantify::classComponents(p.classes, cls);
      pieces.addView(members, quantify::mainComponents(ptrs, frames.camera, *recon.poses[frame], p.classes, labels,
                                                       kDetectedShare));
    }
  }
  const auto groups = pieces.groups();
  if (groups.empty()) return;
  std::vector<std::optional<quantify::TraceLength>> joinedTraces;
  for (const auto& g : groups) {
    joinedTraces.push_back(g.size() == 1 ? traces[g.front()] : std::nullopt);
    if (g.size() == 1) continue;
    std::string ids;
    for (int k : g) ids += (ids.empty() ? "" : ", ") + std::to_string(clusters.instances[k].id);
    spdlog::info("quantify: {} pieces {} joined (the views that detected them hold them in one mask region)",
                 dm::kClasses[clusters.instances[g.front()].cls].name, ids);
  }
  clusters = cluster::joinInstances(clusters, cloud.cloud.points, groups);
  hits = joinHits(groups, hits);
  traces = std::move(joinedTraces);
  inst = instancePoints(clusters, cloud);
}

// Each crack's points with its trace's line (about a point per mm, quantify::TraceLength::line) added; the other
// instances as they are.
std::vector<InstancePoints> alongTraces(const std::vector<InstancePoints>& inst,
                                        const std::vector<std::optional<quantify::TraceLength>>& traces) {
  std::vector<InstancePoints> out = inst;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (isLineClass(out[i].cls) && i < traces.size() && traces[i])
      for (const auto& q : traces[i]->line) out[i].points.push_back(q.cast<float>());
  return out;
}

// The line-class instances as they are, the others without points: a second count of views for the cracks alone
// (the area instances keep the first).
std::vector<InstancePoints> linesOnly(std::vector<InstancePoints> inst) {
  for (auto& x : inst)
    if (!isLineClass(x.cls)) x.points.clear();
  return inst;
}

}  // namespace

Quantified quantifyStage(const RunContext& ctx, const FrameSet& frames, const Reconstruction& recon, const Cloud& cloud,
                         const VoteResult& votes, const cluster::ClusterResult& clustered) {
  const RunConfig& cfg = ctx.config;
  quantify::CrackOptions crackOptions = cfg.crack;
  crackOptions.transfer = frames.transfer;
  crackOptions.check();
  if (cfg.measureViews < 1) throw std::invalid_argument("quantify.measure_views must be >= 1");
  if (cfg.widthViews < 1) throw std::invalid_argument("quantify.width_views must be >= 1");
  Quantified q;
  q.tables = quantify::loadGradeTables(cfg.grades.string(), cfg.standards);
  q.clusters = clustered;
  auto inst = instancePoints(q.clusters, cloud);
  auto hits = viewHits(frames, recon, inst);
  auto traces = regroupByTraces(frames, recon, cloud, cfg.minSize.crackLengthMm, q.clusters, inst, hits);
  joinAreaPieces(frames, recon, cloud, q.clusters, inst, hits, traces);
  const cluster::ClusterResult& clusters = q.clusters;
  // A crack is measured along its trace, not only where its points are: the vote keeps a point where half the
  // views that see it detected it, so a crack's points stop short of its thin ends, which its trace reaches.
  const auto seeds = alongTraces(inst, traces);
  const auto seedHits = viewHits(frames, recon, linesOnly(seeds));
  std::map<int, std::vector<std::pair<int, ViewHits>>> byFrame;  // frame -> (instance, hits)
  std::vector<std::vector<ViewHits>> chosen(inst.size());
  for (std::size_t i = 0; i < inst.size(); ++i) {
    const bool line = isLineClass(inst[i].cls);
    chosen[i] = quantify::bestViews(line ? seedHits[i] : hits[i], line ? cfg.widthViews : cfg.measureViews);
    for (const auto& h : chosen[i]) byFrame[h.frame].push_back({static_cast<int>(i), h});
  }
  Measurements m;
  m.byInstance.resize(inst.size());
  m.cracks.resize(inst.size());
  m.margins.resize(inst.size());
  {
    Progress bar("measure", byFrame.size());
    for (const auto& [frame, list] : byFrame) {
      FrameProduct p = frames.load(frame, kImage | kClasses | kDepth | kArea);
      measureFrame(ctx, frames, recon, frame, p, list, seeds, chosen, clusters, crackOptions, m);
      bar.tick();
    }
  }
  q.maskMargin = applyMaskMargin(clusters, m);
  const Widths widths = crackWidths(recon, m, crackOptions);
  const auto areas = cutAreaTraces(frames, recon, clusters, inst, hits, m);
  for (std::size_t i = 0; i < inst.size(); ++i)
    q.records.push_back(defectRecord(clusters.instances[i], votes.labels, inst[i], chosen[i], m.byInstance[i],
                                     cfg.densifyOptions.voxelMm, q.tables,
                                     {widths.fused[i] ? &*widths.fused[i] : nullptr, &widths.calibration,
                                      traces[i] ? &*traces[i] : nullptr, areas[i] ? &*areas[i] : nullptr}));
  q.crops = std::move(m.crops);
  return q;
}

}  // namespace dm::run
