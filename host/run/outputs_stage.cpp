#include "outputs_stage.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

#include "core/classes.h"
#include "core/version.h"
#include "io/atomic_write.h"
#include "report/defects_json.h"
#include "report/html_report.h"
#include "report/ifc.h"
#include "report/inspection_map.h"
#include "report/las.h"
#include "report/ply.h"
#include "interrupt.h"
#include "run_status.h"
#include "stage_cache.h"

namespace dm::run {

namespace fs = std::filesystem;

namespace {

void writeCloud(const fs::path& out, const Cloud& cloud, const VoteResult& votes, const cluster::ClusterResult& clusters,
                bool las) {
  report::LabelledCloud lc{cloud.cloud.points, cloud.cloud.rgb, votes.labels.cls, clusters.instanceOf};
  for (std::size_t i = 0; i < lc.cls.size(); ++i)
    if (lc.instance[i] < 0) lc.cls[i] = -1;  // noise points of no defect
  report::writePly(out / "points.ply", lc);
  if (las) report::writeLas(out / "points.las", lc);
}

// The world's up as the cameras held it: the sum of their -y axes (not normalised; zero without cameras).
Eigen::Vector3d camerasUp(const Reconstruction& recon) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (int i : recon.used()) up += -(recon.poses[i]->R.transpose() * Eigen::Vector3d::UnitY());
  return up;
}

// Where the cameras were: their mean centre, or NaN without cameras.
Eigen::Vector3d camerasCentre(const Reconstruction& recon) {
  if (recon.used().empty()) return Eigen::Vector3d::Constant(NAN);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int i : recon.used()) centre += recon.poses[i]->center();
  return centre / static_cast<double>(recon.used().size());
}

report::PlaneSegmentation surfaces(const Reconstruction& recon, const Cloud& cloud) {
  return report::segmentPlanes(cloud.cloud.points, camerasUp(recon));
}

void writeMap(const RunContext& ctx, const Reconstruction& recon, const report::PlaneSegmentation& seg, const Cloud& cloud,
              const cluster::ClusterResult& clusters, const Quantified& q) {
  report::MapInput mi{&cloud.cloud.points,      &cloud.cloud.rgb, &clusters.instanceOf, &q.records,
                      ctx.config.densifyOptions.voxelMm, ctx.config.mapPixelsPerMetre};
  mi.viewpoint = camerasCentre(recon);
  report::writeInspectionMap(mi, seg, ctx.config.out / "inspection_map.png", ctx.config.out / "inspection_map.svg");
}

// The IFC bodies: each defect's from its own points (ifc_geometry.h; an area's on a raster at the point
// spacing), the host's from the surfaces.
report::IfcBodies ifcBodies(const Cloud& cloud, const cluster::ClusterResult& clusters, const Quantified& q,
                            const report::PlaneSegmentation& seg, double voxelMm) {
  std::map<int, std::vector<Eigen::Vector3f>> pointsOf;
  for (std::size_t i = 0; i < clusters.instanceOf.size(); ++i)
    if (clusters.instanceOf[i] >= 0) pointsOf[clusters.instanceOf[i]].push_back(cloud.cloud.points[i]);
  report::IfcBodies b;
  b.host = report::hostBody(seg);
  for (const auto& d : q.records) {
    const auto& pts = pointsOf[d.id];
    if (isLineClass(d.cls)) {
      // A crack below the resolution is drawn at its limit: the body shows where it is, not a width it lacks.
      const auto* w = d.find("mean_width_mm");
      const double width = d.belowResolution || !w || !(w->value > 0) ? std::max(d.resolutionLimitMm, 0.1) : w->value;
      b.defects.push_back(report::crackBody(pts, d, width));
    } else {
      b.defects.push_back(report::areaBody(pts, d, voxelMm));
    }
  }
  return b;
}

// The cloud for the report's 3D view: every defect point (thinned evenly only past the budget), then an even
// share of the rest up to kViewPoints; defect points in their class colour.
constexpr std::size_t kViewPoints = 250000;
report::ReportCloud reportCloud(const RunContext& ctx, const Reconstruction& recon, const Cloud& cloud,
                                const VoteResult& votes, const cluster::ClusterResult& clusters) {
  report::ReportCloud rc;
  const auto& pts = cloud.cloud.points;
  // The view's ids are 16-bit: a defect beyond them is drawn as a point of no defect.
  auto instanceOf = [&](std::size_t i) { return clusters.instanceOf[i] < 32767 ? clusters.instanceOf[i] : -1; };
  std::vector<std::size_t> defect, other;
  for (std::size_t i = 0; i < pts.size(); ++i) (instanceOf(i) >= 0 ? defect : other).push_back(i);
  auto take = [&](const std::vector<std::size_t>& from, std::size_t budget) {
    const std::size_t n = std::min(from.size(), budget);
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t i = from[k * from.size() / n];
      rc.xyz.insert(rc.xyz.end(), {pts[i].x(), pts[i].y(), pts[i].z()});
      const int cls = instanceOf(i) >= 0 ? votes.labels.cls[i] : -1;
      const auto c = cls >= 0 ? classColour(cls) : cloud.cloud.rgb[i];
      rc.rgb.insert(rc.rgb.end(), {c[0], c[1], c[2]});
      rc.instance.push_back(static_cast<std::int16_t>(instanceOf(i)));
    }
  };
  take(defect, kViewPoints);
  take(other, kViewPoints - std::min(kViewPoints, rc.instance.size()));
  rc.pointMm = static_cast<float>(ctx.config.densifyOptions.voxelMm);
  if (!rc.instance.empty()) {  // the points' 5-95 % box per axis: far stray points do not set the first view
    std::array<float, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      std::vector<float> v;
      for (std::size_t k = a; k < rc.xyz.size(); k += 3) v.push_back(rc.xyz[k]);
      auto at = [&](double q) {
        auto it = v.begin() + static_cast<std::ptrdiff_t>(q * (v.size() - 1));
        std::nth_element(v.begin(), it, v.end());
        return *it;
      };
      lo[a] = at(0.05), hi[a] = at(0.95);
      rc.centre[a] = 0.5f * (lo[a] + hi[a]);
    }
    rc.radius = std::max(100.0f, 0.5f * std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
  }
  Eigen::Vector3d up = camerasUp(recon);
  const Eigen::Vector3d eye = camerasCentre(recon);
  if (up.norm() > 0 && eye.allFinite()) {
    up.normalize();
    rc.up = {float(up.x()), float(up.y()), float(up.z())};
    rc.eye = {float(eye.x()), float(eye.y()), float(eye.z())};
  }
  return rc;
}

void writeHtml(const RunContext& ctx, const DatasetInput& in, const Reconstruction& recon, const Cloud& cloud,
               const VoteResult& votes, const cluster::ClusterResult& clusters, Quantified& q, const OutputFacts& facts,
               const std::string& name) {
  const io::Dataset& ds = in.dataset;
  report::HtmlInput hi;
  const io::InspectionInfo& info = ds.inspection;
  const std::string structure = info.structure.empty() ? name : info.structure;
  hi.title = "Inspection report: " + structure + (info.element.empty() ? "" : ", " + info.element);
  hi.header.structure = structure;
  hi.header.element = info.element.empty() ? "(not given in dataset.json \"inspection\")" : info.element;
  hi.header.inspector = info.inspector.empty() ? "(not given in dataset.json \"inspection\")" : info.inspector;
  hi.header.organisation = info.organisation;
  hi.header.inspectionDate = info.date.empty() ? "(not given; the run: " + isoNowUtc().substr(0, 10) + ")" : info.date;
  hi.header.sequence = (info.sequence.empty() ? ds.root.filename().string() : info.sequence) + " (" +
                       std::to_string(ds.frames.size()) + " RGB-D frames)";
  char method[256];
  std::snprintf(method, sizeof method, "defectmap %s: %s; two-stage multi-view voting (tau1 %.2f, tau2 %.2f); "
                "DBSCAN with direction split; widths from the crack's contrast deficit fused over views",
                fullVersion().c_str(), recon.source.c_str(), ctx.config.vote.tau1, ctx.config.vote.tau2);
  hi.header.method = method;
  hi.header.device = facts.device;
  hi.header.generated = isoNowUtc();
  hi.scene = ds.file.string();
  hi.defects = &q.records;
  hi.crops = std::move(q.crops);
  std::ifstream png(ctx.config.out / "inspection_map.png", std::ios::binary);
  hi.mapPng.assign(std::istreambuf_iterator<char>(png), std::istreambuf_iterator<char>());
  std::ifstream svg(ctx.config.out / "inspection_map.svg", std::ios::binary);
  hi.mapSvg.assign(std::istreambuf_iterator<char>(svg), std::istreambuf_iterator<char>());
  hi.cloud = reportCloud(ctx, recon, cloud, votes, clusters);
  hi.standards = q.tables;
  hi.facts = {{"frames used", std::to_string(facts.framesUsed) + " of " + std::to_string(ds.frames.size())},
              {"poses", recon.source},
              {"points", std::to_string(cloud.cloud.points.size()) + " (" + std::to_string(votes.defectPoints) + " defect points)"}};
  io::writeAtomic(ctx.config.out / "report.html", report::htmlReport(hi));
}

}  // namespace

void writeOutputs(const RunContext& ctx, const DatasetInput& in, const Reconstruction& recon, const Cloud& cloud,
                  const VoteResult& votes, const cluster::ClusterResult& clusters, Quantified& q, const OutputFacts& facts) {
  const RunConfig& cfg = ctx.config;
  const io::Dataset& ds = in.dataset;
  // The cloud first: defects.json records its hash, so `eval` knows the points.ply it was written with.
  writeCloud(cfg.out, cloud, votes, clusters, cfg.las);
  throwIfInterrupted();
  const report::DefectsSummary summary{ds.file.string(),          static_cast<int>(ds.frames.size()), facts.framesUsed,
                                       cloud.cloud.points.size(), votes.defectPoints,                recon.source,
                                       hashFile(cfg.out / "points.ply"),  q.maskMargin};
  io::writeAtomic(cfg.out / "defects.json", report::defectsJson(q.records, summary, q.tables).dump(1) + "\n");
  throwIfInterrupted();
  const auto seg = surfaces(recon, cloud);
  writeMap(ctx, recon, seg, cloud, clusters, q);
  throwIfInterrupted();
  const std::string name = ds.root.filename().string().empty() ? "structure" : ds.root.filename().string();
  if (cfg.ifc) report::writeIfc(cfg.out / "defects.ifc", q.records, ifcBodies(cloud, clusters, q, seg, cfg.densifyOptions.voxelMm), name, isoNowUtc());
  throwIfInterrupted();
  writeSparse(cfg.out / "sparse", ds, recon);
  throwIfInterrupted();
  if (cfg.html) writeHtml(ctx, in, recon, cloud, votes, clusters, q, facts, name);
}

}  // namespace dm::run
