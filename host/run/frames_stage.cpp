#include "frames_stage.h"

#include <spdlog/spdlog.h>

#include <fstream>
#include <mutex>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "detect/classical.h"
#include "detect/frame_masks.h"
#include "io/format_error.h"
#include "io/image_file.h"
#include "progress.h"
#include "stage_cache.h"
#include "vote/cull.h"

namespace dm::run {

namespace fs = std::filesystem;

namespace {

std::vector<unsigned char> readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw io::FormatError(p.string() + ": cannot be opened");
  return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::string optionsKey(const RunConfig& c, const DatasetInput& in) {
  std::ostringstream s;
  s.precision(17);
  s << "frame-product-2\n" << in.rigKey << '\n' << in.classKey << '\n' << c.detector << ' ' << c.minConfidence << ' '
    << c.maskScale << '\n';
  return s.str();
}

cv::Mat decodeRgb(const io::Frame& f, const std::vector<unsigned char>& bytes, const geom::Camera& cam) {
  const cv::Mat m = io::decodeImage(bytes, cv::IMREAD_COLOR, f.rgb);
  if (m.cols != cam.width || m.rows != cam.height)
    throw io::FormatError(f.rgb.string() + ": image is " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                          ", the RGB camera is " + std::to_string(cam.width) + "x" + std::to_string(cam.height));
  return m;
}

struct Maker {
  const RunContext& ctx;
  const DatasetInput& in;
  scale::Aligner& aligner;
  const std::string options;
  const FrameSet& set;

  // The frame's product, made from its files (already read and hashed).
  FrameProduct make(int i, const FrameInfo& info, const std::vector<unsigned char>& rgb,
                    const std::vector<unsigned char>& depthBytes) {
    const io::Dataset& ds = in.dataset;
    const io::Frame& f = ds.frames[i];
    FrameProduct p;
    p.key = info.key;
    p.frame = i;
    p.image = decodeRgb(f, rgb, ds.rgb);
    p.width = p.image.cols;
    p.height = p.image.rows;
    std::vector<detect::MaskInstance> inst;
    if (ctx.config.detector == "classical") {
      inst = detect::detectClassical(p.image);
    } else {
      detect::MaskReadOptions mo;
      mo.minConfidence = ctx.config.minConfidence;
      inst = detect::readFrameMasks(f.masks, ds.rgb.width, ds.rgb.height, in.classes, mo);
    }
    p.instances = static_cast<std::uint32_t>(inst.size());
    p.classes = detect::rasterize(inst, ds.rgb.width, ds.rgb.height, 1.0);
    if (ctx.config.maskScale != 1.0) p.voteClasses = detect::rasterize(inst, ds.rgb.width, ds.rgb.height, ctx.config.maskScale);
    const cv::Mat& vr = p.voteRaster();
    p.voteWidth = vr.cols;
    p.voteHeight = vr.rows;
    DepthAndArea maps = aligner.alignMaps(io::decodeDepth(ds, f, depthBytes));
    p.depth = std::move(maps.depth);
    p.area = std::move(maps.area);
    if (const auto r = vote::depthRange(p.depth)) p.depthMin = r->first, p.depthMax = r->second;
    return p;
  }

  FrameInfo process(int i) {
    const io::Frame& f = in.dataset.frames[i];
    const auto rgb = readBytes(f.rgb), depth = readBytes(f.depth);
    FrameInfo info;
    info.rgbHash = hashBytes(rgb.data(), rgb.size());
    info.depthHash = hashBytes(depth.data(), depth.size());
    if (ctx.config.detector == "masks" && !f.masks.empty()) info.masksHash = hashFile(f.masks);
    info.key = hashKey(options + info.rgbHash + ' ' + info.depthHash + ' ' + info.masksHash);
    if (ctx.config.resume)
      if (const auto old = readProduct(set.fileOf(i), info.key, 0)) {
        info.instances = old->instances, info.depthMin = old->depthMin, info.depthMax = old->depthMax;
        info.reused = true;
        return info;
      }
    const FrameProduct p = make(i, info, rgb, depth);
    info.instances = p.instances, info.depthMin = p.depthMin, info.depthMax = p.depthMax;
    writeProduct(set.fileOf(i), p);
    return info;
  }
};

}  // namespace

fs::path FrameSet::fileOf(int frame) const {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.bin", frame);
  return dir / name;
}

FrameProduct FrameSet::load(int frame, unsigned sections) const {
  auto p = readProduct(fileOf(frame), frames.at(frame).key, sections);
  if (!p) throw std::runtime_error(fileOf(frame).string() + ": the frame product is missing or damaged (run again without --resume)");
  return std::move(*p);
}

scale::AlignedFrame FrameSet::maps(FrameProduct& p) const {
  return scale::withScales(p.width, p.height, {std::move(p.depth), std::move(p.area)}, fx, fy, rays);
}

std::size_t FrameSet::reused() const {
  std::size_t n = 0;
  for (const auto& f : frames) n += f.reused;
  return n;
}

std::uint64_t FrameSet::maskInstances() const {
  std::uint64_t n = 0;
  for (const auto& f : frames) n += f.instances;
  return n;
}

FrameSet makeFrames(const RunContext& ctx, const DatasetInput& in) {
  const io::Dataset& ds = in.dataset;
  const geom::Camera depthCam = ds.depthRegistered ? ds.rgb : ds.depth;
  scale::Aligner aligner(ctx.backend, depthCam, ds.rgb, ds.depthRegistered ? geom::Pose{} : ds.depthToRgb, ds.depthScaleMm);
  FrameSet set;
  set.dir = ctx.stages / "frames";
  fs::create_directories(set.dir);
  set.camera = aligner.outputCamera();
  set.fx = aligner.params().scale.fx;
  set.fy = aligner.params().scale.fy;
  set.rays.assign(aligner.outputRays().begin(), aligner.outputRays().end());
  set.frames.resize(ds.frames.size());
  for (const auto& f : ds.frames) set.imageNames.push_back(f.rgb.filename().string());
  set.transfer = ds.transfer;
  Maker maker{ctx, in, aligner, optionsKey(ctx.config, in), set};
  Progress bar("frames", ds.frames.size());
  std::exception_ptr failure;
  std::mutex failureLock;
#pragma omp parallel for schedule(dynamic, 1) num_threads(2)
  for (int i = 0; i < static_cast<int>(ds.frames.size()); ++i) {
    try {
      {
        std::lock_guard lock(failureLock);
        if (failure) continue;
      }
      set.frames[i] = maker.process(i);
      bar.tick();
    } catch (...) {
      std::lock_guard lock(failureLock);
      if (!failure) failure = std::current_exception();
    }
  }
  if (failure) std::rethrow_exception(failure);
  std::string all;
  for (const auto& f : set.frames) all += f.key + ' ';
  set.key = hashKey("frames1 " + all);
  return set;
}

}  // namespace dm::run
