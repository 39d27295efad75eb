#include "reconstruct_stage.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <map>
#include <sstream>

#include "progress.h"
#include "sfm/colmap_diagnosis.h"
#include "sfm/colmap_runner.h"
#include "sfm/metric_scale.h"
#include "stage_cache.h"

namespace dm::run {

namespace fs = std::filesystem;
using nlohmann::json;

std::vector<int> Reconstruction::used() const {
  std::vector<int> v;
  for (std::size_t i = 0; i < poses.size(); ++i)
    if (poses[i]) v.push_back(static_cast<int>(i));
  return v;
}

void scaleToMetric(const DatasetInput& in, const FrameSet& frames, io::ColmapModel& m, json& report) {
  const auto images = io::imagesOfFrames(m, in.dataset.frames);
  std::vector<double> ratios;
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (!images[i]) continue;
    const io::ColmapImage& im = m.images.at(*images[i]);
    const FrameProduct p = frames.load(static_cast<int>(i), kDepth);
    for (const auto& o : im.points2D) {
      if (o.point3D < 0) continue;
      const int u = static_cast<int>(std::lround(o.x)), v = static_cast<int>(std::lround(o.y));
      if (u < 0 || v < 0 || u >= p.width || v >= p.height) continue;
      const float sensor = p.depth[std::size_t(v) * p.width + u];
      if (!(sensor > 0)) continue;
      const auto& q = m.points.at(static_cast<std::uint64_t>(o.point3D));
      const double z = im.pose.apply(Eigen::Vector3d(q.x, q.y, q.z)).z();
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

// The model's poses by frame, its points and their tracks as frame indices.
void takeModel(const io::ColmapModel& m, const io::Dataset& d, Reconstruction& r) {
  const auto images = io::imagesOfFrames(m, d.frames);
  std::map<std::uint32_t, std::uint32_t> frameOf;
  for (std::size_t i = 0; i < images.size(); ++i)
    if (images[i]) r.poses[i] = m.images.at(*images[i]).pose, frameOf[*images[i]] = static_cast<std::uint32_t>(i);
  r.trackOffsets.assign(1, 0);
  for (const auto& [id, p] : m.points) {
    r.sparsePoints.emplace_back(float(p.x), float(p.y), float(p.z));
    r.sparseRgb.push_back({p.r, p.g, p.b});
    std::vector<std::uint32_t> t;
    for (const auto& e : p.track)
      if (const auto it = frameOf.find(e.image); it != frameOf.end()) t.push_back(it->second);
    std::sort(t.begin(), t.end());
    t.erase(std::unique(t.begin(), t.end()), t.end());
    r.trackFrames.insert(r.trackFrames.end(), t.begin(), t.end());
    r.trackOffsets.push_back(static_cast<std::uint32_t>(r.trackFrames.size()));
  }
}

std::vector<sfm::ColmapImageInput> colmapImages(const io::Dataset& d) {
  std::vector<sfm::ColmapImageInput> v;
  for (const auto& f : d.frames) v.push_back({f.name + f.rgb.extension().string(), f.rgb, f.pose});
  return v;
}

sfm::ColmapOptions colmapOptions(const RunConfig& cfg) {
  sfm::ColmapOptions co;
  co.executable = cfg.colmap;
  co.matcher = cfg.matcher;
  co.sequentialOverlap = cfg.sequentialOverlap;
  co.maxImageSize = cfg.siftMaxImageSize;
  return co;
}

using ColmapProgress = std::function<void(const std::string&, int, int)>;

ColmapProgress colmapBar(std::unique_ptr<Progress>& bar) {
  auto current = std::make_shared<std::string>();
  return [&bar, current](const std::string& step, int done, int total) {
    if (step != *current) {
      bar = std::make_unique<Progress>("colmap " + step, std::max(total, 1));
      *current = step;
    }
    bar->set(static_cast<std::size_t>(std::max(0, done)), static_cast<std::size_t>(std::max(total, 1)));
  };
}

Reconstruction fromModel(io::ColmapModel m, const DatasetInput& in, const FrameSet& frames, const std::string& source) {
  Reconstruction r;
  r.poses.resize(in.dataset.frames.size());
  modelReport(m, r.report);
  scaleToMetric(in, frames, m, r.report);
  takeModel(m, in.dataset, r);
  r.source = source;
  return r;
}

Reconstruction compute(const RunContext& ctx, const DatasetInput& in, const FrameSet& frames) {
  const RunConfig& cfg = ctx.config;
  const io::Dataset& d = in.dataset;
  if (!cfg.sparse.empty())
    return fromModel(io::readColmapModel(cfg.sparse), in, frames,
                     "COLMAP model " + cfg.sparse.string() + " (scaled to mm by depth)");
  if (cfg.poses == "known" && !d.hasPoses())
    throw std::runtime_error(d.file.string() + ": reconstruct.poses is 'known' but the dataset has no poses");
  std::unique_ptr<Progress> bar;
  if (d.hasPoses() && cfg.poses != "colmap") {
    Reconstruction r;
    r.poses.resize(d.frames.size());
    for (std::size_t i = 0; i < d.frames.size(); ++i) r.poses[i] = d.frames[i].pose;
    r.source = "known poses (" + d.posesSource + ")";
    if (!cfg.densify) {  // sparse points with tracks from COLMAP's triangulator at the known poses
      const auto m = sfm::runColmapTriangulator(colmapOptions(cfg), cfg.out / "colmap", d.rgb, colmapImages(d), colmapBar(bar));
      modelReport(m, r.report);
      takeModel(m, d, r);
      for (std::size_t i = 0; i < d.frames.size(); ++i) r.poses[i] = d.frames[i].pose;  // the known ones stay
    }
    return r;
  }
  spdlog::info("reconstruct: running COLMAP ({} matcher) on {} images", cfg.matcher, d.frames.size());
  io::ColmapModel m = sfm::runColmapMapper(colmapOptions(cfg), cfg.out / "colmap", d.rgb, colmapImages(d), colmapBar(bar));
  bar.reset();
  if (m.images.size() < 3) throw std::runtime_error("COLMAP registered only " + std::to_string(m.images.size()) + " images");
  const std::string source = "COLMAP mapper (" + std::to_string(m.images.size()) + " of " + std::to_string(d.frames.size()) +
                             " images registered, scaled to mm by depth)";
  return fromModel(std::move(m), in, frames, source);
}

// What the stage reads: the known poses' values, or the images (COLMAP), the depth (metric scale) and the model.
std::string keyOf(const RunContext& ctx, const DatasetInput& in, const FrameSet& frames) {
  const RunConfig& cfg = ctx.config;
  const io::Dataset& d = in.dataset;
  std::ostringstream s;
  s.precision(17);
  s << "reconstruct2\n" << in.rigKey << '\n' << cfg.poses << ' ' << cfg.densify << '\n';
  const bool known = cfg.sparse.empty() && d.hasPoses() && cfg.poses != "colmap";
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    const io::Frame& f = d.frames[i];
    s << f.name << ' ' << f.rgb.filename().string() << '\n';
    if (known && f.pose) s << f.pose->R << '\n' << f.pose->t.transpose() << '\n';
    if (!known || !cfg.densify) s << frames.frames[i].rgbHash << ' ' << frames.frames[i].depthHash << '\n';
  }
  if (!known || !cfg.densify)
    s << cfg.matcher << ' ' << cfg.sequentialOverlap << ' ' << cfg.siftMaxImageSize << ' ' << cfg.colmap << '\n';
  if (!cfg.sparse.empty())
    for (const auto& e : fs::directory_iterator(cfg.sparse))
      if (e.is_regular_file()) s << e.path().filename().string() << ' ' << hashFile(e.path()) << '\n';
  return hashKey(s.str());
}

bool load(const fs::path& file, const std::string& key, const io::Dataset& d, Reconstruction& r) {
  auto b = BlobReader::open(file, key);
  if (!b) return false;
  std::vector<double> poses;
  std::vector<std::uint8_t> has;
  std::vector<char> source, report;
  if (!b->get(poses) || !b->get(has) || !b->get(r.sparsePoints) || !b->get(r.sparseRgb) || !b->get(r.trackOffsets) ||
      !b->get(r.trackFrames) || !b->get(source) || !b->get(report))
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

void save(const fs::path& file, const std::string& key, const io::Dataset& d, const Reconstruction& r) {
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
  w.put(r.trackOffsets);
  w.put(r.trackFrames);
  w.put(std::vector<char>(r.source.begin(), r.source.end()));
  w.put(std::vector<char>(rep.begin(), rep.end()));
  w.write(file, key);
}

}  // namespace

Reconstruction reconstruct(const RunContext& ctx, const DatasetInput& in, const FrameSet& frames) {
  const std::string key = keyOf(ctx, in, frames);
  const fs::path file = ctx.stages / "reconstruct.bin";
  Reconstruction r;
  if (ctx.config.resume && load(file, key, in.dataset, r)) {
    r.resumed = true;
  } else {
    r = compute(ctx, in, frames);
    save(file, key, in.dataset, r);
  }
  r.key = key;
  const auto used = r.used();
  if (used.empty()) throw std::runtime_error("reconstruct: no frame has a pose");
  if (used.size() < in.dataset.frames.size()) {
    std::vector<std::string> missing;
    for (std::size_t i = 0; i < r.poses.size(); ++i)
      if (!r.poses[i]) missing.push_back(in.dataset.frames[i].name);
    const bool colmap = r.source.find("COLMAP") != std::string::npos;
    if (colmap)
      spdlog::warn("reconstruct: COLMAP registered {} of {} images; left out: {}; to register them, {}", used.size(),
                   in.dataset.frames.size(), sfm::nameList(missing), sfm::colmapAdvice("mapper"));
    else
      spdlog::warn("reconstruct: {} of {} frames have no pose and are left out: {}", missing.size(),
                   in.dataset.frames.size(), sfm::nameList(missing));
  }
  return r;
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
