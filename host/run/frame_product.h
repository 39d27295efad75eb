// A frame's products (DESIGN.md: each frame is read and turned into its products once): everything a later
// stage needs of one frame, so that none of them reads the frame's files again. One file per frame in
// OUT/stages/frames/: a header (the key of the inputs it was made from, the sizes and the frame's figures)
// and LZ4-compressed sections, the float maps byte-plane shuffled first (their exponent bytes then compress
// to almost nothing). A stage loads only the sections it needs.
#pragma once
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace dm::run {

// Sections of a product file (bit flags).
enum FrameSection : unsigned {
  kImage = 1,        // the RGB image, CV_8UC3 (BGR)
  kClasses = 2,      // class bitmasks at the RGB size, CV_16U (bit c: inside a mask of class c)
  kVoteClasses = 4,  // the same rasterized at the vote's mask scale (only when that scale is not 1)
  kDepth = 8,        // aligned depth in the RGB camera frame, mm, 0 = none
  kArea = 16,        // tilt-aware footprint area per pixel, mm², NaN = none
  kAllSections = 31,
};

struct FrameProduct {
  // Header: always read.
  std::string key;
  int frame = -1;                       // index in the dataset
  int width = 0, height = 0;            // the RGB image
  int voteWidth = 0, voteHeight = 0;    // the vote's mask raster (equal to the image when its scale is 1)
  std::uint32_t instances = 0;          // mask instances (or detections) in the frame
  float depthMin = 0, depthMax = 0;     // nearest and farthest aligned depth (mm); 0 when none
  // Sections: filled when asked for.
  cv::Mat image, classes, voteClasses;
  std::vector<float> depth, area;
  // The vote's raster: voteClasses when the file has it, else classes.
  const cv::Mat& voteRaster() const { return voteClasses.empty() ? classes : voteClasses; }
};

// Writes atomically (throws std::runtime_error naming the file). Sections present in `p` are written.
void writeProduct(const std::filesystem::path& file, const FrameProduct& p);
// nullopt when the file is missing, was made from another key, or is damaged (then it is made again).
std::optional<FrameProduct> readProduct(const std::filesystem::path& file, const std::string& key, unsigned sections);

}  // namespace dm::run
