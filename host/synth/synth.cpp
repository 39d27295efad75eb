#include "synth.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/classes.h"
#include "io/colmap_model.h"
#include "render.h"

namespace dm::synth {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string frameName(int i) {
  char b[16];
  std::snprintf(b, sizeof b, "%06d", i);
  return b;
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + p.string());
}

void writeImage(const fs::path& p, const cv::Mat& m, const std::vector<int>& params = {}) {
  if (!cv::imwrite(p.string(), m, params)) throw std::runtime_error("cannot write " + p.string());
}

std::string rgbName(const std::string& frame, const Photometry& ph) { return frame + (ph.jpegQuality > 0 ? ".jpg" : ".png"); }

json photometryJson(const Photometry& p) {
  return {{"transfer", p.transfer.name()},
          {"blur_sigma_px", p.blurSigmaPx},
          {"read_noise_dn", p.readNoiseDn},
          {"shot_noise", p.shotNoise},
          {"vignetting", p.vignetting},
          {"exposure_range", {p.exposureMin, p.exposureMax}},
          {"jpeg_quality", p.jpegQuality},
          {"tone_range", {p.toneMin, p.toneMax}},
          {"texture_gain", p.textureGain},
          {"crack_reflectance_range", {p.crackReflectanceMin, p.crackReflectanceMax}},
          {"crack_reflectance_variation", p.crackReflectanceVariation}};
}

json cameraJson(const geom::Camera& c) {
  return {{"model", "opencv"}, {"width", c.width}, {"height", c.height}, {"fx", c.fx},
          {"fy", c.fy},        {"cx", c.cx},       {"cy", c.cy},         {"distortion", c.dist}};
}

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// COLMAP text model of the ground-truth poses (mm), FULL_OPENCV camera with COLMAP's corner pixel origin.
void writeColmapText(const fs::path& dir, const geom::Camera& c, const std::vector<geom::Pose>& poses, const Photometry& ph) {
  io::ColmapModel m;
  m.cameras[1] = io::fromCamera(c);
  for (std::size_t i = 0; i < poses.size(); ++i)
    m.images[static_cast<std::uint32_t>(i + 1)] = {poses[i], 1, rgbName(frameName(static_cast<int>(i)), ph), {}};
  io::writeColmapModel(m, dir, io::ColmapFormat::Text);
}

// TUM RGB-D trajectory: timestamp tx ty tz qx qy qz qw, camera->world, metres.
std::string tumTrajectory(const std::vector<geom::Pose>& poses, double fps) {
  std::ostringstream s;
  s << "# defectmap synth ground truth: timestamp tx ty tz qx qy qz qw (camera to world, metres)\n";
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const geom::Pose cw = poses[i].inverse();
    Eigen::Quaterniond q(cw.R);
    q.normalize();
    if (q.w() < 0) q.coeffs() *= -1;
    s << std::fixed << std::setprecision(6) << i / fps << ' ' << std::setprecision(9) << cw.t.x() / 1000 << ' '
      << cw.t.y() / 1000 << ' ' << cw.t.z() / 1000 << ' ' << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w()
      << '\n';
  }
  return s.str();
}

json gtJson(const SynthOptions& o, const World& w, const Sensor& sensor, const std::vector<double>& exposure) {
  json j;
  j["format"] = "defectmap-synth-gt";
  j["version"] = 1;
  j["units"] = "mm";
  j["preset"] = o.preset;
  j["seed"] = o.seed;
  j["trajectory"] = o.trajectory.kind;
  j["photometry"] = photometryJson(w.photometry);
  j["frame_exposure"] = exposure;
  j["depth_noise"] = {{"sigma_base_mm", sensor.noise.baseMm},
                      {"sigma_relative", sensor.noise.relative},
                      {"min_range_mm", sensor.noise.minRangeMm},
                      {"max_range_mm", sensor.noise.maxRangeMm},
                      {"max_incidence_deg", sensor.noise.maxIncidenceDeg},
                      {"dropout", sensor.noise.dropout}};
  const DetectorOptions& d = o.detector;
  j["detector"] = {{"input_size", d.inputSize},
                   {"systematic_miss", d.systematicMiss},
                   {"detect_prob", d.detectProb},
                   {"size_half_px", d.sizeHalfPx},
                   {"angle_exponent", d.angleExponent},
                   {"min_visible", d.minVisible},
                   {"dilate_px", d.dilatePx},
                   {"jitter_px", d.jitterPx},
                   {"confusion", d.confusion},
                   {"distractor_rate", d.distractorRate},
                   {"random_fp_per_image", d.randomFpPerImage}};
  j["class_names"] = kClassNames;
  for (const Surface& f : w.scene.surfaces) {
    json s = {{"id", f.id},          {"name", f.name},        {"origin", vec(f.origin)},
              {"u", vec(f.u)},       {"v", vec(f.v)},         {"normal", vec(f.normal())},
              {"width_mm", f.width}, {"height_mm", f.height}, {"openings", json::array()}};
    for (const Opening& op : f.openings) s["openings"].push_back({op.s0, op.t0, op.s1, op.t1});
    j["surfaces"].push_back(s);
  }
  // What a detector may take for a defect (texture.h): stains (centre, radii, angle), formwork joints (the
  // segment's ends) and tie holes (centre, radius), on their surface (mm); how many frames saw and masked each is
  // added once the detector has run.
  j["distractors"] = json::array();
  for (std::size_t i = 0; i < w.texture.distractors().size(); ++i) {
    const Distractor& d = w.texture.distractors()[i];
    j["distractors"].push_back({{"id", i},
                                {"kind", d.kind == Distractor::Stain ? "stain" : d.kind == Distractor::Joint ? "joint" : "tie_hole"},
                                {"surface", d.surface},
                                {"a", {d.a.x(), d.a.y()}},
                                {"b", {d.b.x(), d.b.y()}},
                                {"angle", d.angle}});
  }
  j["defects"] = json::array();
  for (const Defect& df : w.defects) {
    const Surface& f = w.scene.surfaces[df.surface];
    json e = {{"id", df.id},
              {"class", df.cls},
              {"class_name", kClassNames[df.cls]},
              {"surface", df.surface},
              {"shape", df.shape},
              {"group", df.group},
              {"kind", df.isCrack() ? "polyline" : "polygon"}};
    for (const auto& p : df.points) {
      e["surface_points"].push_back({p.x(), p.y()});
      e["points_3d"].push_back(vec(f.point(p.x(), p.y())));
    }
    if (df.isCrack()) {
      e["widths_mm"] = df.widths;
      e["interior_reflectance"] = df.reflectance;
    }
    e["bbox_surface"] = {df.lo.x(), df.lo.y(), df.hi.x(), df.hi.y()};
    json m = {{"area_mm2", df.area}};
    if (df.isCrack()) {
      m["length_mm"] = df.length;
      m["end_to_end_mm"] = df.endToEnd;
      m["mean_width_mm"] = df.meanWidth;
      m["max_width_mm"] = df.maxWidth;
    }
    e["measurements"] = m;
    j["defects"].push_back(e);
  }
  return j;
}

json datasetJson(const SynthOptions& o, const Sensor& s, const Photometry& ph, int frames) {
  json j;
  j["format"] = "defectmap-dataset";
  j["version"] = 1;
  j["units"] = "mm";
  j["rgb_camera"] = cameraJson(s.rgb);
  j["depth_camera"] = cameraJson(s.depth);
  json R = json::array();
  for (int r = 0; r < 3; ++r) R.push_back({s.depthToRgb.R(r, 0), s.depthToRgb.R(r, 1), s.depthToRgb.R(r, 2)});
  j["depth_to_rgb"] = {{"rotation", R}, {"translation_mm", vec(s.depthToRgb.t)}};
  j["depth_scale_mm"] = 1.0;
  j["transfer"] = ph.transfer.name();  // the camera's transfer curve, as a dataset states it
  j["class_names"] = kClassNames;
  j["poses"] = {{"format", "colmap_text"}, {"path", "gt_sparse"}};
  j["source"] = {{"generator", "defectmap synth"}, {"preset", o.preset}, {"seed", o.seed}};
  // What a recording would say of itself, for the report's header.
  const std::string structure = o.preset == "diaphragm" ? "synthetic box girder" : "synthetic abutment";
  const std::string element = o.preset == "diaphragm" ? "diaphragm cell: end wall, side walls, ceiling"
                              : o.preset == "ci"        ? "wall and footing step (small)"
                                                        : "wall on a footing step, with a pilaster";
  j["inspection"] = {{"structure", structure},
                     {"element", element},
                     {"sequence", "defectmap synth --preset " + o.preset + " --seed " + std::to_string(o.seed)}};
  for (int i = 0; i < frames; ++i) {
    const std::string n = frameName(i);
    j["frames"].push_back({{"name", n},
                           {"rgb", "rgb/" + rgbName(n, ph)},
                           {"depth", "depth/" + n + ".png"},
                           {"masks", "masks/" + n + ".txt"},
                           {"label_map", "masks/" + n + ".png"}});
  }
  return j;
}

// The simulated detector's bookkeeping in gt.json: the defect-level proxy, and how many frames saw and masked
// each distractor (gtJson lists them).
void addDetectorStats(json& gt, const DetectorStats& st) {
  gt["detector_stats"] = {
      {"note", "defect-level proxy from the simulator's bookkeeping; the pipeline's eval measures the real figures"},
      {"ground_truth", st.groundTruth},
      {"detected_in_some_view", st.detectedAnywhere},
      {"distractor_clusters", st.distractorClusters},
      {"random_false_positives", st.randomFalsePositives},
      {"precision_without_voting", st.precisionNoVote},
      {"recall_without_voting", st.recallNoVote},
      {"precision_with_voting", st.precisionVote},
      {"recall_with_voting", st.recallVote}};
  for (std::size_t i = 0; i < gt["distractors"].size(); ++i) {
    const auto it = st.distractorFrames.find(static_cast<int>(i));
    const auto [seen, masked] = it == st.distractorFrames.end() ? std::pair<int, int>{0, 0} : it->second;
    gt["distractors"][i]["frames_seen"] = seen;
    gt["distractors"][i]["frames_masked"] = masked;
  }
}

// Every frame rendered, detected and written into `tmp` (rgb/, depth/, gt_masks/, masks/) on o.threads threads;
// what the detector saw in each. Throws naming the first frame that failed.
std::vector<DetectionLog> renderFrames(const SynthOptions& o, const World& world, const Sensor& sensor,
                                       const std::vector<geom::Pose>& poses, const std::vector<double>& exposure,
                                       const fs::path& tmp, const Progress& progress) {
  const Photometry& photometry = world.photometry;
  const std::vector<int> rgbParams =
      photometry.jpegQuality > 0 ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, photometry.jpegQuality} : std::vector<int>{};
  const RayTable rgbRays = makeRayTable(sensor.rgb, 1);
  const RayTable depthRays = makeRayTable(sensor.depth, 2);
  const int n = static_cast<int>(poses.size());
  std::vector<DetectionLog> logs(poses.size());
  std::atomic<int> next{0}, done{0};
  std::mutex mu;
  std::string error;
  auto work = [&] {
    for (int i = next++; i < n; i = next++) {
      try {
        const std::uint64_t fseed = o.seed * 1000003ull + static_cast<std::uint64_t>(i);
        const RgbFrame f = renderRgb(world, sensor, rgbRays, poses[i], exposure[i], fseed);
        const cv::Mat depth = renderDepth(world, sensor, depthRays, poses[i], fseed ^ 0xD3D3);
        const auto dets = simulateDetections(world, sensor.rgb, poses[i], f, o.detector, o.seed, i, &logs[i]);
        const std::string name = frameName(i);
        writeImage(tmp / "rgb" / rgbName(name, photometry), f.bgr, rgbParams);
        writeImage(tmp / "depth" / (name + ".png"), depth);
        writeImage(tmp / "gt_masks" / (name + ".png"), f.instance);
        writeImage(tmp / "masks" / (name + ".png"), toLabelMap(dets, f.bgr.cols, f.bgr.rows));
        writeText(tmp / "masks" / (name + ".txt"), toYoloSeg(dets, f.bgr.cols, f.bgr.rows));
      } catch (const std::exception& e) {
        std::lock_guard lock(mu);
        if (error.empty()) error = "frame " + std::to_string(i) + ": " + e.what();
        next = n;
      }
      const int d = ++done;
      if (progress) {
        std::lock_guard lock(mu);
        progress(d, n);
      }
    }
  };
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (!error.empty()) throw std::runtime_error(error);
  return logs;
}

}  // namespace

SynthOptions withPresetDefaults(SynthOptions o) {
  const bool ci = o.preset == "ci";
  if (o.rgbWidth == 0) o.rgbWidth = ci ? 768 : 3840;
  if (o.rgbHeight == 0) o.rgbHeight = ci ? 432 : 2160;
  if (o.depthWidth == 0) o.depthWidth = ci ? 256 : 512;
  if (o.depthHeight == 0) o.depthHeight = ci ? 256 : 512;
  if (o.trajectory.frames == 0) o.trajectory.frames = defaultFrames(o.preset, o.trajectory.kind);
  return o;
}

Sensor makeSensor(const SynthOptions& o) {
  Sensor s = femtoBoltLike(o.rgbWidth, o.rgbHeight, o.depthWidth, o.depthHeight);
  s.noise = o.depthNoise;
  s.rgbSamples = o.rgbSamples;
  return s;
}

SynthSummary generateDataset(const SynthOptions& options, const fs::path& out, const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const SynthOptions o = withPresetDefaults(options);
  if (o.rgbWidth < 16 || o.rgbHeight < 16 || o.depthWidth < 8 || o.depthHeight < 8)
    throw std::invalid_argument("image sizes are too small (RGB at least 16x16, depth at least 8x8)");
  if (fs::exists(out)) {
    if (!o.force) throw std::runtime_error(out.string() + " exists; pass --force to replace it");
    if (!fs::exists(out / "gt.json"))
      throw std::runtime_error(out.string() +
                               " exists and is not a defectmap synth folder (no gt.json); not replacing it");
  }
  std::mt19937_64 rng(o.seed * 0x2545F4914F6CDD1Dull + 1);
  Scene scene = makeScene(o.preset);
  auto defects = generateDefects(scene, defaultPlan(o.preset), rng);
  const auto poses = makeTrajectory(scene, o.trajectory, rng);
  const Photometry photometry = drawPhotometry(o.photometry, o.seed);
  std::vector<double> exposure;
  for (std::size_t i = 0; i < poses.size(); ++i)
    exposure.push_back(std::uniform_real_distribution<double>(photometry.exposureMin, photometry.exposureMax)(rng));
  const World world(std::move(scene), std::move(defects), o.seed, photometry);
  const Sensor sensor = makeSensor(o);

  DetectorStats summaryStats;
  const fs::path tmp = out.parent_path() / (out.filename().string() + ".partial-" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  for (const char* d : {"rgb", "depth", "masks", "gt_masks"}) fs::create_directories(tmp / d);
  try {
    const int n = static_cast<int>(poses.size());
    const std::vector<DetectionLog> logs = renderFrames(o, world, sensor, poses, exposure, tmp, progress);
    writeText(tmp / "dataset.json", datasetJson(o, sensor, photometry, n).dump(2) + "\n");
    json gt = gtJson(o, world, sensor, exposure);
    summaryStats = detectorStats(static_cast<int>(world.defects.size()), logs);
    addDetectorStats(gt, summaryStats);
    writeText(tmp / "gt.json", gt.dump(1) + "\n");
    writeColmapText(tmp / "gt_sparse", sensor.rgb, poses, photometry);
    writeText(tmp / "gt_trajectory.txt", tumTrajectory(poses, 5.0));
  } catch (...) {
    std::error_code ec;
    fs::remove_all(tmp, ec);
    throw;
  }
  if (fs::exists(out)) fs::remove_all(out);
  fs::rename(tmp, out);
  SynthSummary s;
  s.frames = static_cast<int>(poses.size());
  s.defects = static_cast<int>(world.defects.size());
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.out = out;
  s.stats = summaryStats;
  return s;
}

}  // namespace dm::synth
