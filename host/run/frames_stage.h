// The frames stage of `run`: every frame read once and turned into its products (frame_product.h): the image,
// the class raster of its masks (or of the classical detector), the depth aligned to the RGB image with its
// footprint-area map (depth_warp + scale_map on the backend). Products depend on the frame's files and the rig,
// not on poses, so they come first and every later stage (the metric scale of a COLMAP model included) reads
// them instead of the files. Each product is keyed by the content of its frame's files and the options it
// used; with --resume an unchanged frame is not made again. Frames are processed two at a time, so reading
// and decoding overlap the kernels.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dataset_stage.h"
#include "frame_product.h"
#include "run_context.h"
#include "scale/align.h"

namespace dm::run {

struct FrameInfo {
  std::string key;                            // the product's key
  std::string rgbHash, depthHash, masksHash;  // content of the frame's files ("" where it has none)
  std::uint32_t instances = 0;
  float depthMin = 0, depthMax = 0;
  bool reused = false;  // the product of an earlier run was still valid
};

class FrameSet {
 public:
  std::filesystem::path dir;
  std::vector<FrameInfo> frames;  // per dataset frame
  std::vector<std::string> imageNames;  // the RGB file names, for the records
  TransferCurve transfer;         // the images' transfer curve (the dataset's)
  geom::Camera camera;            // the RGB camera the products are in
  float fx = 0, fy = 0;           // the focal lengths scale_map divides by (sx = d / fx)
  std::vector<iface::vec2> rays;  // the camera's per-pixel rays
  std::string key;                // of all frames' keys, in order

  std::filesystem::path fileOf(int frame) const;
  // Throws std::runtime_error naming the file when the product is gone or damaged.
  FrameProduct load(int frame, unsigned sections) const;
  // The depth and area sections of `p` moved into the four maps (sx and sy derived exactly).
  scale::AlignedFrame maps(FrameProduct& p) const;
  std::size_t reused() const;
  std::uint64_t maskInstances() const;
};

FrameSet makeFrames(const RunContext& ctx, const DatasetInput& input);

}  // namespace dm::run
