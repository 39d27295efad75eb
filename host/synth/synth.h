// `defectmap synth`: a synthetic RGB-D inspection dataset with exact ground truth.
// Output folder (all written under a temporary name, renamed when complete):
//   dataset.json        both cameras, the depth->RGB extrinsic, depth units, the frame list
//   rgb/NNNNNN.png      colour images (.jpg when the photometry compresses)   depth/NNNNNN.png  16-bit depth (mm)
//   masks/NNNNNN.txt    simulated detector output, YOLO-seg with confidences (ultralytics save_txt+save_conf)
//   masks/NNNNNN.png    the same as a class-index label map (0 background, class + 1)
//   gt_masks/NNNNNN.png 16-bit ground-truth instance map (defect id + 1, 0 none)
//   gt_sparse/          ground-truth poses as a COLMAP text model (mm; FULL_OPENCV cameras; no points)
//   gt_trajectory.txt   the same poses TUM-style: time tx ty tz qx qy qz qw, camera->world, metres
//   gt.json             surfaces, defects with 3D geometry and true measurements, generator options
// Same options and seed -> byte-identical files, whatever the thread count.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include "detector.h"
#include "photometry.h"
#include "sensor.h"
#include "trajectory.h"

namespace dm::synth {

struct SynthOptions {
  std::string preset = "ci";
  std::uint64_t seed = 0;
  TrajectoryOptions trajectory;         // frames 0: the preset's default
  int rgbWidth = 0, rgbHeight = 0;      // 0: the preset's default
  int depthWidth = 0, depthHeight = 0;  // 0: the preset's default
  int rgbSamples = 8;                   // supersampling side near defects and edges
  DetectorOptions detector;
  DepthNoise depthNoise;
  PhotometryOptions photometry;  // the camera's response and the look of the surfaces (random by default)
  int threads = 0;     // 0: all cores
  bool force = false;  // replace an existing synth output folder
};

struct SynthSummary {
  int frames = 0;
  int defects = 0;
  double seconds = 0;
  std::filesystem::path out;
  DetectorStats stats;
};

using Progress = std::function<void(int done, int total)>;

// Resolves preset defaults (sizes) into the options.
SynthOptions withPresetDefaults(SynthOptions o);
Sensor makeSensor(const SynthOptions& resolved);

SynthSummary generateDataset(const SynthOptions& options, const std::filesystem::path& out,
                             const Progress& progress = {});

}  // namespace dm::synth
