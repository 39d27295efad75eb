// Camera pose files. Everything returns world->camera poses in millimetres; files that store camera->world
// (TUM, 7-Scenes, Redwood .log, most SLAM logs) are inverted on load, metres are scaled to mm.
#pragma once
#include <istream>
#include <string>
#include <vector>

#include "geom/pose.h"

namespace dm::io {

struct StampedPose {
  double timestamp = 0;
  geom::Pose pose;  // world -> camera, mm
};

// TUM RGB-D: "timestamp tx ty tz qx qy qz qw" (camera->world, metres, quaternion scalar last); '#' comments.
std::vector<StampedPose> readTumTrajectory(std::istream& in, const std::string& source);
// The same without a timestamp ("tx ty tz qx qy qz qw" per line, e.g. slambook2's pose.txt).
std::vector<geom::Pose> readTxyzQxyzw(std::istream& in, const std::string& source);
// A 4x4 row-major camera->world matrix in metres (7-Scenes frame-*.pose.txt).
geom::Pose readMatrix4CamToWorld(std::istream& in, const std::string& source);
// Redwood/Open3D .log: per frame "i j k" and a 4x4 camera->world matrix (metres).
std::vector<geom::Pose> readRedwoodLog(std::istream& in, const std::string& source);

}  // namespace dm::io
