// The reconstruct stage of `run`: camera poses (mm, world -> camera) for the dataset's frames, from known
// poses, an existing COLMAP model (--sparse) or COLMAP's mapper, and for COLMAP models the metric scale from
// the frames' aligned depth (sfm/metric_scale.h); the sparse points with their colours and tracks (the frames
// that observe each). Cached in OUT/stages/reconstruct.bin under a key of what it read: the poses' values, or
// the content of the images, depth and model files, and the options used.
#pragma once
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dataset_stage.h"
#include "frames_stage.h"
#include "geom/pose.h"
#include "io/colmap_model.h"
#include "run_context.h"

namespace dm::run {

struct Reconstruction {
  std::vector<std::optional<geom::Pose>> poses;  // per dataset frame; nullopt: not registered
  std::vector<Eigen::Vector3f> sparsePoints;     // mm
  std::vector<std::array<std::uint8_t, 3>> sparseRgb;
  std::vector<std::uint32_t> trackOffsets;       // CSR over sparsePoints (size + 1), empty: no tracks
  std::vector<std::uint32_t> trackFrames;        // dataset frame indices, ascending per point
  std::string source;                            // where the poses came from
  nlohmann::json report = nlohmann::json::object();  // scale, its spread, registration, reprojection error
  std::string key;
  bool resumed = false;
  std::vector<int> used() const;                 // frames with a pose
};

Reconstruction reconstruct(const RunContext& ctx, const DatasetInput& input, const FrameSet& frames);

// Scales a COLMAP model to mm by the robust ratio of the frames' aligned depth to the model's depth over its
// tracked observations; fills `report`.
void scaleToMetric(const DatasetInput& input, const FrameSet& frames, io::ColmapModel& model, nlohmann::json& report);

// OUT/sparse: the poses used (and the sparse points), COLMAP text, mm.
void writeSparse(const std::filesystem::path& dir, const io::Dataset& d, const Reconstruction& r);

}  // namespace dm::run
