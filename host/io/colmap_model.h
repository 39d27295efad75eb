// COLMAP sparse models (cameras, images, points3D; and the rigs and frames of COLMAP >= 3.12's text layout),
// read and written in COLMAP's binary and text formats. In memory, pixel coordinates are OpenCV's (centre of
// the top-left pixel at 0,0): COLMAP's corner origin (+0.5) is converted at the boundary, for principal points
// and for 2D observations. Readers take streams, check every count and id, and throw FormatError naming the
// source and the line or byte offset; they are fuzzed in the tests.
#pragma once
#include <cstdint>
#include <filesystem>
#include <istream>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"

namespace dm::io {

struct ColmapCamera {
  std::string model;           // SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV, ...
  int width = 0, height = 0;
  std::vector<double> params;  // COLMAP's order, principal point in COLMAP's corner origin
};

struct Observation {
  double x = 0, y = 0;                // OpenCV pixel convention
  std::int64_t point3D = -1;          // -1: not triangulated
};

struct ColmapImage {
  geom::Pose pose;                    // world -> camera
  std::uint32_t camera = 0;
  std::string name;
  std::vector<Observation> points2D;
};

struct TrackElement {
  std::uint32_t image = 0, point2D = 0;
};

struct ColmapPoint {
  double x = 0, y = 0, z = 0;
  std::uint8_t r = 0, g = 0, b = 0;
  double error = 0;
  std::vector<TrackElement> track;
};

// rigs.txt / frames.txt (kept and written back; the image poses in images.txt stay authoritative).
struct ColmapRig {
  std::string line;  // the data after RIG_ID, validated token by token
};
struct ColmapFrame {
  std::string line;  // the data after FRAME_ID
};

struct ColmapModel {
  std::map<std::uint32_t, ColmapCamera> cameras;
  std::map<std::uint32_t, ColmapImage> images;
  std::map<std::uint64_t, ColmapPoint> points;
  std::map<std::uint32_t, ColmapRig> rigs;
  std::map<std::uint32_t, ColmapFrame> frames;
};

// Number of parameters of a COLMAP camera model; nullopt for an unknown name. Model ids as in COLMAP.
std::optional<int> colmapModelParams(const std::string& model);
std::optional<std::string> colmapModelName(int id);
std::optional<int> colmapModelId(const std::string& model);

// The camera as an OpenCV pinhole + distortion model; throws FormatError for models it cannot express (fisheye).
geom::Camera toCamera(const ColmapCamera& c, const std::string& source);
ColmapCamera fromCamera(const geom::Camera& c);  // FULL_OPENCV

// Stream readers (source names the file in errors). Cross-references (image -> camera, point <-> observation)
// are checked by `validate`, which the folder reader calls.
void readCamerasText(std::istream& in, const std::string& source, ColmapModel& m);
void readImagesText(std::istream& in, const std::string& source, ColmapModel& m);
void readPointsText(std::istream& in, const std::string& source, ColmapModel& m);
void readRigsText(std::istream& in, const std::string& source, ColmapModel& m);
void readFramesText(std::istream& in, const std::string& source, ColmapModel& m);
void readCamerasBinary(std::istream& in, const std::string& source, ColmapModel& m);
void readImagesBinary(std::istream& in, const std::string& source, ColmapModel& m);
void readPointsBinary(std::istream& in, const std::string& source, ColmapModel& m);
void validate(const ColmapModel& m, const std::string& source);

void writeCamerasText(std::ostream& out, const ColmapModel& m);
void writeImagesText(std::ostream& out, const ColmapModel& m);
void writePointsText(std::ostream& out, const ColmapModel& m);
void writeCamerasBinary(std::ostream& out, const ColmapModel& m);
void writeImagesBinary(std::ostream& out, const ColmapModel& m);
void writePointsBinary(std::ostream& out, const ColmapModel& m);

// A model folder: binary (.bin) when cameras.bin exists, else text; rigs.txt/frames.txt when present.
ColmapModel readColmapModel(const std::filesystem::path& dir);
enum class ColmapFormat { Text, Binary };
// Writes into `dir` (created), each file under a temporary name renamed when complete.
void writeColmapModel(const ColmapModel& m, const std::filesystem::path& dir, ColmapFormat format);

}  // namespace dm::io
