// The reconstruct stage of `run`: camera poses (mm, world -> camera) for the dataset's frames, from known
// poses, an existing COLMAP model (--sparse) or COLMAP's mapper, and for COLMAP models the metric scale from
// depth (sfm/metric_scale.h); the sparse points with their colours.
#pragma once
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "config.h"
#include "geom/pose.h"
#include "io/colmap_model.h"
#include "io/dataset.h"

namespace dm::engine {
class Context;
}

namespace dm::run {

struct Reconstruction {
  std::vector<std::optional<geom::Pose>> poses;  // per dataset frame; nullopt: not registered
  std::vector<Eigen::Vector3f> sparsePoints;     // mm
  std::vector<std::array<std::uint8_t, 3>> sparseRgb;
  std::string source;                            // where the poses came from
  nlohmann::json report = nlohmann::json::object();  // scale, its spread, registration, reprojection error
};

Reconstruction reconstruct(engine::Context* ctx, const RunConfig& config, const io::Dataset& dataset);

// Scales a COLMAP model to mm by the robust depth ratio over its tracked observations; fills `report`.
void scaleToMetric(engine::Context* ctx, const io::Dataset& dataset, io::ColmapModel& model, nlohmann::json& report);

bool loadReconstruction(const std::filesystem::path& file, const std::string& key, const io::Dataset& d, Reconstruction& r);
void saveReconstruction(const std::filesystem::path& file, const std::string& key, const io::Dataset& d, const Reconstruction& r);
// OUT/sparse: the poses used (and the sparse points), COLMAP text, mm.
void writeSparse(const std::filesystem::path& dir, const io::Dataset& d, const Reconstruction& r);

}  // namespace dm::run
