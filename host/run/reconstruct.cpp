#include "reconstruct.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <map>

#include "progress.h"
#include "scale/align.h"
#include "sfm/colmap_runner.h"
#include "sfm/metric_scale.h"
#include "stage_cache.h"

namespace dm::run {

namespace fs = std::filesystem;
using nlohmann::json;

void scaleToMetric(engine::Context* ctx, const io::Dataset& d, io::ColmapModel& m, json& report) {
  const geom::Camera depthCam = d.depthRegistered ? d.rgb : d.depth;
  scale::Aligner aligner(ctx, depthCam, d.rgb, d.depthRegistered ? geom::Pose{} : d.depthToRgb, d.depthScaleMm);
  std::map<std::string, std::size_t> frameOf;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    frameOf[d.frames[i].rgb.filename().string()] = i;
    frameOf[d.frames[i].name] = i;
  }
  std::vector<double> ratios;
  for (const auto& [id, im] : m.images) {
    const auto it = frameOf.find(im.name);
    if (it == frameOf.end()) continue;
    const auto al = aligner.align(io::readDepth(d, d.frames[it->second]));
    for (const auto& o : im.points2D) {
      if (o.point3D < 0) continue;
      const int u = static_cast<int>(std::lround(o.x)), v = static_cast<int>(std::lround(o.y));
      if (u < 0 || v < 0 || u >= al.width || v >= al.height) continue;
      const float sensor = al.depth[std::size_t(v) * al.width + u];
      if (!(sensor > 0)) continue;
      const auto& p = m.points.at(static_cast<std::uint64_t>(o.point3D));
      const double z = im.pose.apply(Eigen::Vector3d(p.x, p.y, p.z)).z();
      if (z > 0) ratios.push_back(sensor / z);
    }
  }
  const auto e = sfm::robustScale(ratios);
  for (auto& [id, im] : m.images) im.pose.t *= e.scale;
  for (auto& [id, p] : m.points) p.x *= e.scale, p.y *= e.scale, p.z *= e.scale;
  report["metric_scale"] = {{"scale_mm_per_unit", e.scale}, {"mad", e.mad}, {"relative_spread", e.relativeSpread()},
                            {"observations", e.count}};
  spdlog::info("metric scale: {:.6g} mm per model unit (MAD {:.3g}, {} observations)", e.scale, e.mad, e.count);
}

namespace {

void modelReport(const io::ColmapModel& m, json& report) {
  double track = 0, err = 0;
  for (const auto& [id, p] : m.points) track += p.track.size(), err += p.error;
  report["registered_images"] = m.images.size();
  report["points3D"] = m.points.size();
  report["mean_track_length"] = m.points.empty() ? 0.0 : track / m.points.size();
  report["mean_reprojection_error_px"] = m.points.empty() ? 0.0 : err / m.points.size();
}

void takePoints(const io::ColmapModel& m, Reconstruction& r) {
  for (const auto& [id, p] : m.points) {
    r.sparsePoints.emplace_back(float(p.x), float(p.y), float(p.z));
    r.sparseRgb.push_back({p.r, p.g, p.b});
  }
}

std::vector<sfm::ColmapImageInput> colmapImages(const io::Dataset& d) {
  std::vector<sfm::ColmapImageInput> v;
  for (const auto& f : d.frames) v.push_back({f.name + f.rgb.extension().string(), f.rgb, f.pose});
  return v;
}

}  // namespace

Reconstruction reconstruct(engine::Context* ctx, const RunConfig& cfg, const io::Dataset& d) {
  Reconstruction r;
  r.poses.resize(d.frames.size());
  if (!cfg.sparse.empty()) {
    io::ColmapModel m = io::readColmapModel(cfg.sparse);
    modelReport(m, r.report);
    scaleToMetric(ctx, d, m, r.report);
    r.poses = io::posesByName(m, d.frames);
    takePoints(m, r);
    r.source = "COLMAP model " + cfg.sparse.string() + " (scaled to mm by depth)";
    return r;
  }
  const bool known = d.hasPoses() && cfg.poses != "colmap";
  if (cfg.poses == "known" && !d.hasPoses())
    throw std::runtime_error(d.file.string() + ": reconstruct.poses is 'known' but the dataset has no poses");
  sfm::ColmapOptions co;
  co.executable = cfg.colmap;
  co.matcher = cfg.matcher;
  co.sequentialOverlap = cfg.sequentialOverlap;
  co.maxImageSize = cfg.siftMaxImageSize;
  std::unique_ptr<Progress> bar;
  std::string current;
  auto progress = [&](const std::string& step, int done, int total) {
    if (step != current) {
      bar = std::make_unique<Progress>("colmap " + step, std::max(total, 1));
      current = step;
    }
    bar->set(static_cast<std::size_t>(std::max(0, done)), static_cast<std::size_t>(std::max(total, 1)));
  };
  if (known) {
    for (std::size_t i = 0; i < d.frames.size(); ++i) r.poses[i] = d.frames[i].pose;
    r.source = "known poses (" + d.posesSource + ")";
    if (!cfg.densify) {  // sparse points with tracks from COLMAP's triangulator at the known poses
      const auto m = sfm::runColmapTriangulator(co, cfg.out / "colmap", d.rgb, colmapImages(d), progress);
      modelReport(m, r.report);
      takePoints(m, r);
    }
    return r;
  }
  spdlog::info("reconstruct: running COLMAP ({} matcher) on {} images", cfg.matcher, d.frames.size());
  io::ColmapModel m = sfm::runColmapMapper(co, cfg.out / "colmap", d.rgb, colmapImages(d), progress);
  bar.reset();
  modelReport(m, r.report);
  if (m.images.size() < 3) throw std::runtime_error("COLMAP registered only " + std::to_string(m.images.size()) + " images");
  scaleToMetric(ctx, d, m, r.report);
  r.poses = io::posesByName(m, d.frames);
  takePoints(m, r);
  r.source = "COLMAP mapper (" + std::to_string(m.images.size()) + " of " + std::to_string(d.frames.size()) +
             " images registered, scaled to mm by depth)";
  return r;
}

bool loadReconstruction(const fs::path& file, const std::string& key, const io::Dataset& d, Reconstruction& r) {
  auto b = BlobReader::open(file, key);
  if (!b) return false;
  std::vector<double> poses;
  std::vector<std::uint8_t> has;
  std::vector<char> source, report;
  if (!b->get(poses) || !b->get(has) || !b->get(r.sparsePoints) || !b->get(r.sparseRgb) || !b->get(source) || !b->get(report))
    return false;
  if (has.size() != d.frames.size() || poses.size() != 12 * d.frames.size()) return false;
  r.poses.assign(d.frames.size(), std::nullopt);
  for (std::size_t i = 0; i < has.size(); ++i) {
    if (!has[i]) continue;
    geom::Pose p;
    for (int k = 0; k < 9; ++k) p.R(k / 3, k % 3) = poses[12 * i + k];
    for (int k = 0; k < 3; ++k) p.t[k] = poses[12 * i + 9 + k];
    r.poses[i] = p;
  }
  r.source.assign(source.begin(), source.end());
  r.report = json::parse(std::string(report.begin(), report.end()), nullptr, false);
  return !r.report.is_discarded();
}

void saveReconstruction(const fs::path& file, const std::string& key, const io::Dataset& d, const Reconstruction& r) {
  std::vector<double> poses(12 * d.frames.size(), 0);
  std::vector<std::uint8_t> has(d.frames.size(), 0);
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    if (!r.poses[i]) continue;
    has[i] = 1;
    for (int k = 0; k < 9; ++k) poses[12 * i + k] = r.poses[i]->R(k / 3, k % 3);
    for (int k = 0; k < 3; ++k) poses[12 * i + 9 + k] = r.poses[i]->t[k];
  }
  const std::string rep = r.report.dump();
  BlobWriter w;
  w.put(poses);
  w.put(has);
  w.put(r.sparsePoints);
  w.put(r.sparseRgb);
  w.put(std::vector<char>(r.source.begin(), r.source.end()));
  w.put(std::vector<char>(rep.begin(), rep.end()));
  w.write(file, key);
}

void writeSparse(const fs::path& dir, const io::Dataset& d, const Reconstruction& r) {
  io::ColmapModel m;
  m.cameras[1] = io::fromCamera(d.rgb);
  std::uint32_t id = 1;
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    if (!r.poses[i]) continue;
    io::ColmapImage im;
    im.pose = *r.poses[i];
    im.camera = 1;
    im.name = d.frames[i].rgb.filename().string();
    m.images[id++] = im;
  }
  for (std::size_t i = 0; i < r.sparsePoints.size(); ++i) {
    io::ColmapPoint p;
    p.x = r.sparsePoints[i].x();
    p.y = r.sparsePoints[i].y();
    p.z = r.sparsePoints[i].z();
    p.r = r.sparseRgb[i][0];
    p.g = r.sparseRgb[i][1];
    p.b = r.sparseRgb[i][2];
    m.points[i + 1] = p;  // tracks are not carried over (points.ply has the labels)
  }
  io::writeColmapModel(m, dir, io::ColmapFormat::Text);
}

}  // namespace dm::run
