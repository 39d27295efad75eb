// The COLMAP command-line tools (Debian's 3.8, CPU only) run as child processes in a work folder: feature
// extraction with the calibrated intrinsics fixed, sequential or exhaustive matching, then the mapper with
// intrinsics not refined, or, when poses are known, the point triangulator. Output is parsed for progress and
// kept whole in the work folder's colmap.log. Failures are one clear line naming the step and the log.
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"
#include "io/colmap_model.h"

namespace dm::sfm {

struct ColmapOptions {
  std::string executable = "colmap";
  std::string matcher = "sequential";  // sequential | exhaustive
  int sequentialOverlap = 10;
  int maxImageSize = 3200;  // SiftExtraction.max_image_size: COLMAP's default; 4K frames are downscaled to it
  int threads = -1;         // -1: all cores
};

struct ColmapImageInput {
  std::string name;                   // unique file name inside the work folder's images/
  std::filesystem::path file;         // the RGB image
  std::optional<geom::Pose> pose;     // for triangulation with known poses
};

// Progress callback: step name, done, total (total 0 when unknown).
using ColmapProgress = std::function<void(const std::string& step, int done, int total)>;

// Runs extraction, matching and mapping; returns the largest model, in COLMAP's arbitrary scale. Throws
// std::runtime_error naming the failed step and the log.
io::ColmapModel runColmapMapper(const ColmapOptions& o, const std::filesystem::path& work, const geom::Camera& camera,
                                const std::vector<ColmapImageInput>& images, const ColmapProgress& progress = {});
// Extraction, matching and point_triangulator with every image's known pose (mm) fixed.
io::ColmapModel runColmapTriangulator(const ColmapOptions& o, const std::filesystem::path& work, const geom::Camera& camera,
                                      const std::vector<ColmapImageInput>& images, const ColmapProgress& progress = {});

// "colmap 3.8" or empty when the executable cannot be run.
std::string colmapVersion(const std::string& executable);

}  // namespace dm::sfm
