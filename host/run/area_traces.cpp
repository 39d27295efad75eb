#include "area_traces.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "crack_traces.h"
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
  for (std::size_t i = 0; i < n; ++i)
    if (wanted[i] && !hits[i].empty())
      traces[i].emplace(newTrace(frames, recon, clusters.instances[i], hits[i],
                                 std::max(0.5, std::sqrt(std::max(0.0, wanted[i]->sizeMm2)) / 250)));
  std::vector<int> frameList;
  for (const auto& [frame, seen] : byFrame)
    if (std::any_of(seen.begin(), seen.end(), [&](int i) { return traces[i].has_value(); })) frameList.push_back(frame);
  if (frameList.empty()) return std::vector<std::optional<AreaTrace>>(n);
  Progress bar("area traces", frameList.size());
  for (int frame : frameList) {
    const FrameProduct p = frames.load(frame, kClasses | kDepth);
    std::vector<int> add;  // ascending, as byFrame lists them
    for (int i : byFrame.at(frame))
      if (traces[i]) add.push_back(i);
    layFrame(frames, frame, *recon.poses[frame], p, inst, byFrame.at(frame), add, traces);
    bar.tick();
  }
  std::vector<std::optional<AreaTrace>> out(n);
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t i = 0; i < n; ++i) {
    if (!traces[i] || traces[i]->views() == 0) continue;
    const double cell = traces[i]->cellMm();
    out[i] = AreaTrace{traces[i]->keptArea(0.5) * wanted[i]->keep, cell, traces[i]->views(), traces[i]->unseenOutline(0.5)};
  }
  return out;
}

}  // namespace dm::run
