// Every option of `defectmap run`, with its default, from a config file (YAML or JSON; README: "Config") and
// the command line. Unknown keys are errors, so a misspelt option never silently does nothing; numbers are
// range-checked (integers must be integers), so a value is never wrapped, truncated or taken out of range.
// config.cpp lists every option once, for reading, for run.json and for the checks.
#pragma once
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "cluster/instances.h"
#include "cluster/min_size.h"
#include "quantify/crack.h"
#include "quantify/region_refine.h"
#include "sfm/densify.h"
#include "vote/vote.h"

namespace dm::run {

struct RunConfig {
  std::filesystem::path scene;  // dataset.json or its folder
  std::filesystem::path out;
  std::string device;  // auto | gpu | lavapipe | ref | a device index; empty: $DEFECTMAP_DEVICE, else auto
  std::filesystem::path sparse; // an existing COLMAP model instead of reconstructing
  bool resume = false;

  // reconstruct
  std::string poses = "auto";   // auto (known poses when the dataset has them, else COLMAP) | known | colmap
  std::string matcher = "sequential";  // sequential | exhaustive
  int sequentialOverlap = 10;
  int siftMaxImageSize = 3200;  // COLMAP's SiftExtraction.max_image_size
  std::string colmap = "colmap";  // the COLMAP executable
  bool densify = true;
  sfm::DensifyOptions densifyOptions;

  // scale maps
  double maskScale = 1.0;  // mask raster resolution relative to the RGB image (1, 1/2, 1/4)

  // masks
  std::string detector = "masks";  // masks (the dataset's files) | classical
  double minConfidence = 0;
  std::map<std::string, std::string> classAliases;  // the model's class names -> DESIGN.md's

  // vote
  vote::VoteOptions vote;
  int frameBatch = 8;  // frames per voting batch (masks and depths in memory at once)

  // cluster
  cluster::ClusterOptions cluster;
  cluster::MinSize minSize;  // nothing smaller is reported

  // quantify
  quantify::CrackOptions crack;
  int measureViews = 3;             // areas: measure in the k best views and report the median
  quantify::RefineOptions refine;   // areas: each view's region refined from the image (GrabCut)
  int widthViews = 12;              // cracks: measure in up to this many views and fuse them
  std::filesystem::path grades;     // a grades file replacing the built-in tables
  std::vector<std::string> standards;  // the standards to grade by (empty: all in the file)

  // outputs
  bool ifc = true;
  bool html = true;
  bool las = true;  // points.las beside points.ply
  int mapPixelsPerMetre = 400;  // inspection map resolution (PNG)

  nlohmann::json toJson() const;
  // Every option in its range (the config file's rules, for options set in code); throws io::FormatError
  // naming the option.
  void check() const;
};

// Applies a config file (YAML or JSON, by extension; both are parsed as YAML, JSON being a subset) onto `c`.
// Throws io::FormatError naming the file and the unknown key or bad value.
void applyConfigFile(const std::filesystem::path& file, RunConfig& c);
void applyConfigJson(const nlohmann::json& j, const std::string& source, RunConfig& c);

}  // namespace dm::run
