#include "area_traces.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "progress.h"
#include "quantify/crack_trace.h"

namespace dm::run {

std::vector<std::optional<AreaTrace>> areaTraces(const FrameSet& frames, const Reconstruction& recon,
                                                 const cluster::ClusterResult& clusters,
                                                 const std::vector<quantify::InstancePoints>& inst,
                                                 const std::vector<std::vector<quantify::ViewHits>>& hits,
                                                 const std::vector<std::optional<AreaWanted>>& wanted) {
  const std::size_t n = inst.size();
  std::vector<std::optional<quantify::CrackTrace>> traces(n);
  std::map<int, std::vector<int>> byFrame;  // frame -> every instance seen there (the wanted among them traced)
  for (std::size_t i = 0; i < n; ++i)
    for (const auto& h : hits[i]) byFrame[h.frame].push_back(static_cast<int>(i));
  for (std::size_t i = 0; i < n; ++i) {
    if (!wanted[i] || hits[i].empty()) continue;
    const auto& ci = clusters.instances[i];
    Eigen::Vector3d toward = Eigen::Vector3d::Zero();
    std::vector<double> footprint;
    for (const auto& h : hits[i]) {
      toward += (recon.poses[h.frame]->center() - ci.centroid).normalized();
      footprint.push_back(h.distanceMm / frames.camera.fx);
    }
    std::nth_element(footprint.begin(), footprint.begin() + footprint.size() / 2, footprint.end());
    const double cell = std::max({0.5, footprint[footprint.size() / 2], std::sqrt(std::max(0.0, wanted[i]->sizeMm2)) / 250});
    traces[i].emplace(quantify::tracePlane(ci.centroid, ci.axes, ci.extent, toward), cell);
  }
  std::vector<int> frameList;
  for (const auto& [frame, seen] : byFrame)
    if (std::any_of(seen.begin(), seen.end(), [&](int i) { return traces[i].has_value(); })) frameList.push_back(frame);
  if (frameList.empty()) return std::vector<std::optional<AreaTrace>>(n);
  Progress bar("area traces", frameList.size());
  for (int frame : frameList) {
    const FrameProduct p = frames.load(frame, kClasses | kDepth);
    const geom::Pose& pose = *recon.poses[frame];
    std::map<int, std::vector<int>> byClass;
    for (int i : byFrame.at(frame)) byClass[inst[i].cls].push_back(i);
    for (const auto& [cls, members] : byClass) {
      if (std::none_of(members.begin(), members.end(), [&](int i) { return traces[i].has_value(); })) continue;
      std::vector<const quantify::InstancePoints*> ptrs;
      for (int i : members) ptrs.push_back(&inst[i]);
      const auto regions = quantify::wholeRegions(ptrs, frames.camera, pose, p.classes, quantify::classComponents(p.classes, cls));
#pragma omp parallel for schedule(dynamic, 1)
      for (std::size_t k = 0; k < members.size(); ++k)
        if (traces[members[k]] && regions[k].pixels > 0)
          traces[members[k]]->addView(frame, regions[k].mask, p.depth, frames.rays, frames.camera, pose);
    }
    bar.tick();
  }
  std::vector<std::optional<AreaTrace>> out(n);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t i = 0; i < n; ++i) {
    if (!traces[i] || traces[i]->views() == 0) continue;
    const double cell = traces[i]->cellMm();
    out[i] = AreaTrace{traces[i]->keptArea(0.5) * wanted[i]->keep, cell, traces[i]->views()};
  }
  return out;
}

}  // namespace dm::run
