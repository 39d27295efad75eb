#include "densify_stage.h"

#include <spdlog/spdlog.h>

#include <sstream>

#include "progress.h"
#include "stage_cache.h"

namespace dm::run {

namespace {

std::string keyOf(const RunConfig& c, const FrameSet& frames, const Reconstruction& recon) {
  const auto& o = c.densifyOptions;
  std::ostringstream s;
  s.precision(17);
  s << "cloud2\n" << recon.key << '\n' << c.densify << ' ' << o.voxelMm << ' ' << o.pixelStep << ' ' << o.minSamples << ' '
    << o.maxDepthMm << '\n';
  if (c.densify)  // the depth and the colour of the frames it fuses (their masks do not matter here)
    for (int i : recon.used()) s << frames.frames[i].rgbHash << ' ' << frames.frames[i].depthHash << '\n';
  return hashKey(s.str());
}

Cloud fuse(const RunContext& ctx, const FrameSet& frames, const Reconstruction& recon) {
  Cloud c;
  if (!ctx.config.densify) {
    c.cloud.points = recon.sparsePoints;
    c.cloud.rgb = recon.sparseRgb;
    c.cloud.samples.assign(c.cloud.points.size(), 1);
    c.trackOffsets = recon.trackOffsets;
    c.trackFrames = recon.trackFrames;
    return c;
  }
  sfm::VoxelFusion fusion(ctx.config.densifyOptions);
  const auto used = recon.used();
  Progress bar("densify", used.size());
  for (int i : used) {
    const FrameProduct p = frames.load(i, kDepth | kImage);
    fusion.add(frames.camera, *recon.poses[i], p.depth, p.image);
    bar.tick();
  }
  c.cloud = fusion.cloud();
  return c;
}

}  // namespace

Cloud densify(const RunContext& ctx, const FrameSet& frames, const Reconstruction& recon) {
  ctx.config.densifyOptions.check();
  const std::string key = keyOf(ctx.config, frames, recon);
  const auto file = ctx.stages / "cloud.bin";
  Cloud c;
  if (ctx.config.resume)
    if (auto r = BlobReader::open(file, key))
      c.resumed = r->get(c.cloud.points) && r->get(c.cloud.rgb) && r->get(c.cloud.samples) && r->get(c.trackOffsets) &&
                  r->get(c.trackFrames) && c.cloud.rgb.size() == c.cloud.points.size();
  if (!c.resumed) {
    c = fuse(ctx, frames, recon);
    if (c.cloud.points.empty()) throw std::runtime_error("densify: no points (no valid depth in the posed frames?)");
    BlobWriter w;
    w.put(c.cloud.points);
    w.put(c.cloud.rgb);
    w.put(c.cloud.samples);
    w.put(c.trackOffsets);
    w.put(c.trackFrames);
    w.write(file, key);
  }
  c.key = key;
  spdlog::info("densify: {} points ({} mm voxels)", c.cloud.points.size(), ctx.config.densifyOptions.voxelMm);
  return c;
}

}  // namespace dm::run
