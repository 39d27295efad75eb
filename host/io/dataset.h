// A dataset: the RGB and depth cameras, the depth->RGB transform, the depth unit, the frames (RGB, depth,
// masks), and optionally known camera poses, from a `dataset.json` (README: "Input formats"). Paths inside
// are relative to the file's folder. Loading checks the description and that every named file exists; image
// contents are read per frame, when a stage streams them.
#pragma once
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/transfer.h"
#include "geom/camera.h"
#include "geom/pose.h"

namespace dm::io {

struct Frame {
  std::string name;  // unique; COLMAP image names are matched against it and the RGB file name
  std::filesystem::path rgb, depth;
  std::filesystem::path masks;  // .txt YOLO-seg, .json labelme, .png label map; empty: none
  std::optional<double> timestamp;
  std::optional<geom::Pose> pose;  // world -> camera (mm), when the dataset has known poses
};

// Who and what the sequence inspects, for the report's header (dataset.json "inspection"; every field optional).
struct InspectionInfo {
  std::string structure;  // e.g. "Bridge A12, abutment 2"
  std::string element;    // e.g. "east face, footing to bearing shelf"
  std::string inspector;  // the person responsible
  std::string organisation;
  std::string date;       // of the recording, as written (ISO 8601 recommended)
  std::string sequence;   // the recording's own name or id
};

struct Dataset {
  std::filesystem::path root, file;  // folder and dataset.json
  InspectionInfo inspection;
  geom::Camera rgb, depth;           // depth == rgb geometry when registered
  bool depthRegistered = false;      // depth already in RGB geometry
  geom::Pose depthToRgb;             // mm
  double depthScaleMm = 1.0;         // depth value * depthScaleMm = mm
  TransferCurve transfer;            // the RGB images' transfer curve ("transfer"; sRGB when absent)
  std::vector<std::uint16_t> depthInvalid;  // values meaning "no measurement" besides 0 (e.g. 65535)
  std::vector<Frame> frames;
  std::vector<std::string> modelClassNames;  // the masks' class ids in order (empty: DESIGN.md's nine)
  std::map<std::string, std::string> classAliases;
  std::string posesSource;                   // where known poses came from ("" when none)
  bool hasPoses() const;
};

struct ColmapModel;
// Frame poses of a COLMAP model, by image name: the frame's RGB file name, its name, or its name with the RGB
// file's extension, .png or .jpg. nullopt for frames the model does not hold.
std::vector<std::optional<geom::Pose>> posesByName(const ColmapModel& model, const std::vector<Frame>& frames);
// The same matching, giving each frame's image id in the model.
std::vector<std::optional<std::uint32_t>> imagesOfFrames(const ColmapModel& model, const std::vector<Frame>& frames);

// Throws FormatError naming dataset.json (or the file it refers to) and the problem.
Dataset loadDataset(const std::filesystem::path& file);

// Reads a frame's depth as uint16 in the dataset's units (invalid values set to 0), checking size and type.
std::vector<std::uint16_t> readDepth(const Dataset& d, const Frame& f);
// The same from the file's bytes (read once by the caller, who also hashes them).
std::vector<std::uint16_t> decodeDepth(const Dataset& d, const Frame& f, const std::vector<unsigned char>& bytes);
std::vector<std::uint16_t> depthFromImage(const Dataset& d, const Frame& f, const cv::Mat& image);

}  // namespace dm::io
