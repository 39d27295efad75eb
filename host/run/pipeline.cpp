#include "pipeline.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "cluster/instances.h"
#include "detect/classical.h"
#include "detect/frame_masks.h"
#include "engine/context.h"
#include "io/atomic_write.h"
#include "io/colmap_model.h"
#include "io/dataset.h"
#include "io/format_error.h"
#include "progress.h"
#include "quantify/area.h"
#include "quantify/crack.h"
#include "quantify/crack_points.h"
#include "quantify/grades.h"
#include "quantify/views.h"
#include "measure_view.h"
#include "reconstruct.h"
#include "report/defects_json.h"
#include "report/html_report.h"
#include "report/ifc.h"
#include "report/inspection_map.h"
#include "report/ply.h"
#include "scale/align.h"
#include "sfm/colmap_runner.h"
#include "sfm/densify.h"
#include "stage_cache.h"
#include "synth/classes.h"
#include "vote/vote.h"

#ifndef DEFECTMAP_VERSION
#define DEFECTMAP_VERSION "unknown"
#endif

namespace dm::run {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

void checkRunFolder(const fs::path& out) {
  if (!fs::exists(out)) return;
  if (!fs::is_directory(out)) throw std::runtime_error(out.string() + ": exists and is not a folder");
  if (fs::is_empty(out) || fs::exists(out / "run.json") || fs::exists(out / "stages") || fs::exists(out / "run.log")) return;
  throw std::runtime_error(out.string() + ": exists and is not a defectmap run folder (no run.json); not writing into it");
}

namespace {

struct Timer {
  Timer(std::vector<StageTime>& l, std::string n) : list(l), name(std::move(n)) {}
  Timer(const Timer&) = delete;
  Timer& operator=(const Timer&) = delete;
  std::vector<StageTime>& list;
  std::string name;
  Clock::time_point t0 = Clock::now();
  bool resumed = false;
  ~Timer() { list.push_back({name, std::chrono::duration<double>(Clock::now() - t0).count(), resumed}); }
};

cv::Mat readRgb(const io::Frame& f, const geom::Camera& cam) {
  const cv::Mat m = cv::imread(f.rgb.string(), cv::IMREAD_COLOR);
  if (m.empty()) throw io::FormatError(f.rgb.string() + ": cannot be read as an image (missing or corrupt)");
  if (m.cols != cam.width || m.rows != cam.height)
    throw io::FormatError(f.rgb.string() + ": image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                          ", the RGB camera is " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
  return m;
}

struct Masks {
  const RunConfig& config;
  const io::Dataset& dataset;
  detect::ClassMap classes;
  // Class-bitmask raster of a frame at `scale` of the RGB image.
  cv::Mat raster(const io::Frame& f, double scale, const cv::Mat* bgr, int* instances = nullptr) const {
    std::vector<detect::MaskInstance> inst;
    if (config.detector == "classical") {
      const cv::Mat img = bgr ? *bgr : readRgb(f, dataset.rgb);
      inst = detect::detectClassical(img);
    } else {
      detect::MaskReadOptions mo;
      mo.minConfidence = config.minConfidence;
      inst = detect::readFrameMasks(f.masks, dataset.rgb.width, dataset.rgb.height, classes, mo);
    }
    if (instances) *instances = static_cast<int>(inst.size());
    return detect::rasterize(inst, dataset.rgb.width, dataset.rgb.height, scale);
  }
};

std::string isoNow() {
  const std::time_t t = std::time(nullptr);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return b;
}

}  // namespace

RunSummary runPipeline(const RunConfig& cfg) {
  RunSummary summary;
  summary.out = cfg.out;
  std::vector<StageTime>& stages = summary.stages;
  const auto runStart = Clock::now();
  checkRunFolder(cfg.out);

  // ---- dataset ----
  std::optional<Timer> timer;
  timer.emplace(stages, "dataset");
  const io::Dataset ds = io::loadDataset(cfg.scene);
  std::map<std::string, std::string> aliases = ds.classAliases;
  for (const auto& [k, v] : cfg.classAliases) aliases[k] = v;
  Masks masks{cfg, ds, ds.modelClassNames.empty() && aliases.empty() ? detect::ClassMap::identity()
                                                                      : detect::ClassMap::fromModelNames(ds.modelClassNames, aliases)};
  if (cfg.detector == "masks") {
    std::vector<std::string> missing;
    for (const auto& f : ds.frames)
      if (f.masks.empty()) missing.push_back(f.name);
    if (missing.size() == ds.frames.size())
      throw std::runtime_error(ds.file.string() + ": no frame has masks (name them per frame, or run with --detector classical)");
    if (!missing.empty())
      throw std::runtime_error(ds.file.string() + ": frame '" + missing.front() + "' has no masks (" +
                               std::to_string(missing.size()) + " frames lack them)");
    if (std::all_of(ds.frames.begin(), ds.frames.end(), [](const io::Frame& f) { return fs::file_size(f.masks) == 0; }))
      throw std::runtime_error(ds.file.string() + ": the mask files hold no masks at all (every one is empty)");
  }
  fs::create_directories(cfg.out / "stages");
  {
    const fs::path probe = cfg.out / ".write-test";
    std::ofstream t(probe);
    if (!t) throw std::runtime_error(cfg.out.string() + ": cannot write into the output folder");
    t.close();
    fs::remove(probe);
  }
  const std::string datasetText = [&] {
    std::ifstream in(ds.file);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  json optionsJson = cfg.toJson();
  optionsJson.erase("resume");
  optionsJson.erase("out");
  timer.reset();

  // ---- device ----
  std::unique_ptr<engine::Context> ctxOwner;
  if (cfg.device != "ref") {
    engine::ContextOptions co;
    co.device = cfg.device;
    ctxOwner = std::make_unique<engine::Context>(co);
    summary.device = ctxOwner->info().name + " (" + ctxOwner->info().driverName + " " + ctxOwner->info().driverInfo + ")";
  } else {
    summary.device = "reference kernels (no Vulkan)";
  }
  engine::Context* ctx = ctxOwner.get();
  spdlog::info("device: {}", summary.device);

  // ---- reconstruct ----
  timer.emplace(stages, "reconstruct");
  const std::string reconKey = hashKey(datasetText + optionsJson["reconstruct"].dump() + cfg.sparse.string() + "recon1");
  Reconstruction recon;
  bool resumed = false;
  if (cfg.resume) resumed = loadReconstruction(cfg.out / "stages" / "reconstruct.bin", reconKey, ds, recon);
  if (!resumed) {
    recon = reconstruct(ctx, cfg, ds);
    saveReconstruction(cfg.out / "stages" / "reconstruct.bin", reconKey, ds, recon);
  }
  timer->resumed = resumed;
  std::vector<int> used;
  std::vector<std::string> skipped;
  for (std::size_t i = 0; i < ds.frames.size(); ++i)
    (recon.poses[i] ? used.push_back(static_cast<int>(i)) : skipped.push_back(ds.frames[i].name));
  if (used.empty()) throw std::runtime_error("reconstruct: no frame has a pose");
  if (!skipped.empty())
    spdlog::warn("reconstruct: {} of {} frames have no pose and are left out (first: {})", skipped.size(), ds.frames.size(),
                 skipped.front());
  summary.framesUsed = static_cast<int>(used.size());
  timer.reset();

  const geom::Camera depthCam = ds.depthRegistered ? ds.rgb : ds.depth;
  scale::Aligner aligner(ctx, depthCam, ds.rgb, ds.depthRegistered ? geom::Pose{} : ds.depthToRgb, ds.depthScaleMm);

  // ---- scale maps + densify ----
  timer.emplace(stages, "densify");
  const std::string cloudKey = hashKey(reconKey + optionsJson["reconstruct"].dump() + "cloud1");
  sfm::DenseCloud cloud;
  resumed = false;
  if (cfg.resume)
    if (auto r = BlobReader::open(cfg.out / "stages" / "cloud.bin", cloudKey))
      resumed = r->get(cloud.points) && r->get(cloud.rgb) && r->get(cloud.samples);
  if (!resumed) {
    if (cfg.densify) {
      sfm::VoxelFusion fusion(cfg.densifyOptions);
      Progress bar("densify", used.size());
      for (int i : used) {
        const auto& f = ds.frames[i];
        const auto depth = io::readDepth(ds, f);
        const auto al = aligner.align(depth);
        fusion.add(aligner.outputCamera(), *recon.poses[i], al.depth, readRgb(f, ds.rgb));
        bar.tick();
      }
      cloud = fusion.cloud();
    } else {
      cloud.points = recon.sparsePoints;
      cloud.rgb = recon.sparseRgb;
      cloud.samples.assign(cloud.points.size(), 1);
    }
    if (cloud.points.empty()) throw std::runtime_error("densify: no points (no valid depth in the posed frames?)");
    BlobWriter w;
    w.put(cloud.points);
    w.put(cloud.rgb);
    w.put(cloud.samples);
    w.write(cfg.out / "stages" / "cloud.bin", cloudKey);
  }
  timer->resumed = resumed;
  summary.points = cloud.points.size();
  spdlog::info("densify: {} points ({} mm voxels)", cloud.points.size(), cfg.densifyOptions.voxelMm);
  timer.reset();

  // ---- masks + vote ----
  timer.emplace(stages, "vote");
  const std::string voteKey = hashKey(cloudKey + optionsJson["masks"].dump() + optionsJson["vote"].dump() +
                                      optionsJson["scale"].dump() + "vote1");
  std::vector<vote::PointVotes> votes;
  std::vector<std::uint32_t> maskInstances(ds.frames.size(), 0);
  resumed = false;
  if (cfg.resume)
    if (auto r = BlobReader::open(cfg.out / "stages" / "votes.bin", voteKey))
      resumed = r->get(votes) && r->get(maskInstances) && votes.size() == cloud.points.size();
  if (!resumed) {
    std::vector<iface::vec4> pts(cloud.points.size());
    for (std::size_t i = 0; i < pts.size(); ++i) pts[i] = {cloud.points[i].x(), cloud.points[i].y(), cloud.points[i].z(), 1};
    votes.assign(pts.size(), {});
    Progress bar("vote", used.size());
    for (std::size_t b0 = 0; b0 < used.size(); b0 += cfg.frameBatch) {
      const std::size_t b1 = std::min(used.size(), b0 + cfg.frameBatch);
      std::vector<cv::Mat> rasters;
      std::vector<std::vector<float>> depths;
      std::vector<vote::View> views;
      for (std::size_t k = b0; k < b1; ++k) {
        const auto& f = ds.frames[used[k]];
        int n = 0;
        rasters.push_back(masks.raster(f, cfg.maskScale, nullptr, &n));
        maskInstances[used[k]] = static_cast<std::uint32_t>(n);
        depths.push_back(aligner.align(io::readDepth(ds, f)).depth);
      }
      for (std::size_t k = b0; k < b1; ++k) {
        vote::View v;
        v.camera = ds.rgb;
        v.pose = *recon.poses[used[k]];
        v.globalIndex = static_cast<std::uint32_t>(used[k]);
        const cv::Mat& r = rasters[k - b0];
        v.maskWidth = r.cols;
        v.maskHeight = r.rows;
        v.mask = std::span<const std::uint16_t>(r.ptr<std::uint16_t>(), r.total());
        v.depthWidth = ds.rgb.width;
        v.depthHeight = ds.rgb.height;
        v.depth = depths[k - b0];
        views.push_back(v);
        bar.tick();
      }
      const auto part = vote::countVotes(ctx, pts, {}, {}, views, cfg.vote);
      for (std::size_t i = 0; i < votes.size(); ++i) {
        votes[i].observations += part[i].observations;
        votes[i].anyDefect += part[i].anyDefect;
        for (std::size_t c = 0; c < votes[i].perClass.size(); ++c) votes[i].perClass[c] += part[i].perClass[c];
      }
    }
    std::size_t totalMasks = 0;
    for (auto n : maskInstances) totalMasks += n;
    if (totalMasks == 0 && cfg.detector == "masks")
      throw std::runtime_error(ds.file.string() + ": the mask files hold no masks at all (nothing to vote on)");
    BlobWriter w;
    w.put(votes);
    w.put(maskInstances);
    w.write(cfg.out / "stages" / "votes.bin", voteKey);
  }
  timer->resumed = resumed;
  const auto labels = vote::twoStage(votes, cfg.vote.tau1, cfg.vote.tau2, cfg.vote.minViews);
  for (int c : labels.cls) summary.defectPoints += c >= 0;
  spdlog::info("vote: {} of {} points are defect points", summary.defectPoints, votes.size());
  timer.reset();

  // ---- cluster ----
  timer.emplace(stages, "cluster");
  cluster::ClusterResult clusters;
  if (summary.defectPoints > 0) {
    cluster::ClusterOptions co = cfg.cluster;
    if (co.eps <= 0) co.eps = 3.0 * cfg.densifyOptions.voxelMm;  // three voxels: neighbours across a one-voxel gap
    clusters = cluster::clusterDefects(cloud.points, labels.cls, co);
  } else {
    clusters.instanceOf.assign(cloud.points.size(), -1);
  }
  spdlog::info("cluster: {} defects", clusters.instances.size());
  timer.reset();

  // ---- quantify ----
  timer.emplace(stages, "quantify");
  std::vector<quantify::InstancePoints> inst(clusters.instances.size());
  for (std::size_t i = 0; i < inst.size(); ++i) {
    inst[i].cls = clusters.instances[i].cls;
    for (auto p : clusters.instances[i].points) inst[i].points.push_back(cloud.points[p]);
  }
  std::vector<std::vector<quantify::ViewHits>> hits(inst.size());
  {
    Progress bar("views", used.size());
    for (int i : used) {
      quantify::addViewHits(inst, ds.rgb, *recon.poses[i], masks.raster(ds.frames[i], 1.0, nullptr), i, hits);
      bar.tick();
    }
  }
  std::map<int, std::vector<std::pair<int, quantify::ViewHits>>> byFrame;  // frame -> (instance, hits)
  std::vector<std::vector<quantify::ViewHits>> chosen(inst.size());
  for (std::size_t i = 0; i < inst.size(); ++i) {
    chosen[i] = quantify::bestViews(hits[i], cfg.measureViews);
    for (const auto& h : chosen[i]) byFrame[h.frame].push_back({static_cast<int>(i), h});
  }
  std::vector<std::map<int, quantify::MeasuredView>> measured(inst.size());
  std::map<int, std::vector<unsigned char>> crops;
  quantify::CrackOptions crackOptions = cfg.crack;
  std::mutex gpuLock;
  const std::vector<iface::vec2> rays = scale::rayMap(aligner.outputCamera());
  {
    Progress bar("measure", byFrame.size());
    for (const auto& [frame, list] : byFrame) {
      const auto& f = ds.frames[frame];
      const cv::Mat bgr = readRgb(f, ds.rgb);
      const cv::Mat mask = masks.raster(f, 1.0, &bgr);
      const auto al = aligner.align(io::readDepth(ds, f));
      // Per class, which of the instances measured here owns each pixel (nearest projected point).
      std::map<int, cv::Mat> owners;
      std::map<int, std::vector<const quantify::InstancePoints*>> byClass;
      std::vector<int> ownerIndex(list.size());
      for (std::size_t k = 0; k < list.size(); ++k) {
        auto& v = byClass[inst[list[k].first].cls];
        ownerIndex[k] = static_cast<int>(v.size());
        v.push_back(&inst[list[k].first]);
      }
      for (const auto& [cls, members] : byClass) owners[cls] = quantify::ownership(members, aligner.outputCamera(), *recon.poses[frame]);
      std::vector<ViewResult> results(list.size());
      std::exception_ptr failure;
      std::mutex failureLock;
#pragma omp parallel for schedule(dynamic, 1)
      for (std::size_t k = 0; k < list.size(); ++k) {
        try {
          const auto& [i, h] = list[k];
          ViewImage vi{frame, f.rgb.filename().string(), &bgr, &mask, &al, aligner.outputCamera(), *recon.poses[frame], rays,
                       &owners.at(inst[i].cls)};
          results[k] = measureInView(ctx, gpuLock, inst[i], ownerIndex[k], h, vi, cfg.densifyOptions.voxelMm, crackOptions,
                                     !chosen[i].empty() && chosen[i].front().frame == frame);
        } catch (...) {
          std::lock_guard lock(failureLock);
          if (!failure) failure = std::current_exception();
        }
      }
      if (failure) std::rethrow_exception(failure);
      for (std::size_t k = 0; k < list.size(); ++k) {
        const int i = list[k].first;
        if (!results[k].view) continue;
        if (!results[k].crop.empty()) crops[clusters.instances[i].id] = std::move(results[k].crop);
        measured[i][frame] = std::move(*results[k].view);
      }
      bar.tick();
    }
  }
  std::vector<quantify::GradeTable> tables;
  if (!cfg.grades.empty()) {
    std::ifstream in(cfg.grades);
    if (!in) throw io::FormatError(cfg.grades.string() + ": cannot be opened");
    tables = quantify::readGrades(in, cfg.grades.string());
  } else {
    tables = quantify::builtinGrades();
  }
  if (!cfg.standards.empty()) {
    std::vector<quantify::GradeTable> chosenTables;
    for (const auto& id : cfg.standards) {
      auto it = std::find_if(tables.begin(), tables.end(), [&](const auto& t) { return t.id == id; });
      if (it == tables.end()) throw std::runtime_error("quantify.standards: no table '" + id + "' in the grades file");
      chosenTables.push_back(*it);
    }
    tables = chosenTables;
  }
  std::vector<quantify::DefectRecord> records;
  for (std::size_t i = 0; i < inst.size(); ++i) {
    const auto& ci = clusters.instances[i];
    quantify::DefectRecord r;
    r.id = ci.id;
    r.cls = ci.cls;
    r.points = ci.points.size();
    r.centroid = ci.centroid;
    r.axes = ci.axes;
    r.extent = ci.extent;
    double vd = 0, vc = 0;
    for (auto p : ci.points) vd += labels.vd[p], vc += labels.vc[p];
    r.meanVd = vd / ci.points.size();
    r.meanVc = vc / ci.points.size();
    for (const auto& h : chosen[i])
      if (measured[i].count(h.frame)) r.views.push_back(measured[i][h.frame]);
    // Lengths from the views that see a crack whole; when every view cuts it, from its 3D points.
    std::vector<quantify::MeasuredView> whole;
    for (const auto& v : r.views)
      if (!v.truncated) whole.push_back(v);
    r.values = quantify::medianValues(whole.empty() ? r.views : whole);
    if (r.cls == 0 && !r.views.empty()) {
      const auto pl = quantify::crackLengthFromPoints(inst[i].points, cfg.densifyOptions.voxelMm);
      const double u = 2 * std::hypot(0.02 * pl.length, 2 * cfg.densifyOptions.voxelMm);
      r.values.push_back({"length_points_mm", pl.length, u, "mm"});
      r.values.push_back({"end_to_end_points_mm", pl.endToEnd, 2 * std::hypot(0.01 * pl.endToEnd, 2 * cfg.densifyOptions.voxelMm), "mm"});
      r.lengthSource = "image";
      if (whole.empty()) {
        // Widths still come from the images; the lengths from the points.
        r.lengthSource = "points";
        for (auto& v : r.values) {
          if (v.key == "length_mm") v.value = pl.length, v.uncertainty = u;
          if (v.key == "end_to_end_mm") v.value = pl.endToEnd, v.uncertainty = 2 * std::hypot(0.01 * pl.endToEnd, 2 * cfg.densifyOptions.voxelMm);
        }
      }
    }
    int below = 0;
    std::vector<double> limits;
    for (const auto& v : r.views) below += v.belowResolution, limits.push_back(v.resolutionLimitMm);
    r.belowResolution = !r.views.empty() && 2 * below > static_cast<int>(r.views.size());
    if (!limits.empty()) {
      std::sort(limits.begin(), limits.end());
      r.resolutionLimitMm = limits[limits.size() / 2];
    }
    quantify::gradeRecord(r, tables);
    records.push_back(std::move(r));
  }
  timer.reset();

  // ---- outputs ----
  timer.emplace(stages, "outputs");
  report::DefectsSummary ds2{ds.file.string(), static_cast<int>(ds.frames.size()), summary.framesUsed, cloud.points.size(),
                             summary.defectPoints, recon.source};
  const json defects = report::defectsJson(records, ds2, tables);
  io::writeAtomic(cfg.out / "defects.json", defects.dump(1) + "\n");
  report::LabelledCloud lc{cloud.points, cloud.rgb, labels.cls, clusters.instanceOf};
  for (std::size_t i = 0; i < lc.cls.size(); ++i)
    if (lc.instance[i] < 0) lc.cls[i] = -1;  // noise points of no defect
  report::writePly(cfg.out / "points.ply", lc);
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (int i : used) up += -(recon.poses[i]->R.transpose() * Eigen::Vector3d::UnitY());
  const auto seg = report::segmentPlanes(cloud.points, up);
  report::MapInput mi{&cloud.points, &cloud.rgb, &clusters.instanceOf, &records, cfg.densifyOptions.voxelMm, cfg.mapPixelsPerMetre};
  report::writeInspectionMap(mi, seg, cfg.out / "inspection_map.png", cfg.out / "inspection_map.svg");
  const std::string name = ds.root.filename().string().empty() ? "structure" : ds.root.filename().string();
  if (cfg.ifc) report::writeIfc(cfg.out / "defects.ifc", records, name, isoNow());
  writeSparse(cfg.out / "sparse", ds, recon);
  if (cfg.html) {
    report::HtmlInput hi;
    hi.title = "defectmap inspection report: " + name;
    hi.scene = ds.file.string();
    hi.defects = &records;
    hi.crops = std::move(crops);
    std::ifstream png(cfg.out / "inspection_map.png", std::ios::binary);
    hi.mapPng.assign(std::istreambuf_iterator<char>(png), std::istreambuf_iterator<char>());
    hi.standards = tables;
    hi.facts = {{"frames", std::to_string(summary.framesUsed) + " of " + std::to_string(ds.frames.size())},
                {"poses", recon.source},
                {"points", std::to_string(cloud.points.size()) + " (" + std::to_string(summary.defectPoints) + " defect points)"},
                {"device", summary.device}};
    io::writeAtomic(cfg.out / "report.html", report::htmlReport(hi));
  }
  timer.reset();
  summary.defects = records.size();

  json run;
  run["format"] = "defectmap-run";
  run["version"] = DEFECTMAP_VERSION;
  run["options"] = cfg.toJson();
  run["device"] = summary.device;
  run["versions"] = {{"defectmap", DEFECTMAP_VERSION}, {"opencv", CV_VERSION}};
  if (ctx) run["versions"]["vulkan_driver"] = ctx->info().driverName + " " + ctx->info().driverInfo;
  if (recon.source.find("COLMAP") != std::string::npos || fs::exists(cfg.out / "colmap"))
    run["versions"]["colmap"] = sfm::colmapVersion(cfg.colmap);
  run["frames"] = {{"total", ds.frames.size()}, {"used", summary.framesUsed}, {"skipped", skipped}};
  run["reconstruction"] = recon.report;
  run["points"] = cloud.points.size();
  run["defect_points"] = summary.defectPoints;
  run["defects"] = records.size();
  run["stages"] = json::array();
  for (const auto& s : stages) run["stages"].push_back({{"name", s.name}, {"seconds", s.seconds}, {"resumed", s.resumed}});
  run["seconds"] = std::chrono::duration<double>(Clock::now() - runStart).count();
  io::writeAtomic(cfg.out / "run.json", run.dump(1) + "\n");
  return summary;
}

}  // namespace dm::run
