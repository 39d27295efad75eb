// Calibration files users actually have, turned into the RGB and depth camera models and the depth->RGB
// transform of a dataset. Each reader throws FormatError naming the file and the field.
#pragma once
#include <filesystem>
#include <istream>
#include <optional>
#include <string>

#include "geom/camera.h"
#include "geom/pose.h"

namespace dm::io {

struct RgbdCalibration {
  geom::Camera rgb;
  std::optional<geom::Camera> depth;  // nullopt: depth is registered to the RGB image (same camera)
  geom::Pose depthToRgb;              // mm
  std::optional<double> depthScaleMm; // when the file states it
};

// A plain 3x3 K (row-major, whitespace-separated), optionally followed by distortion coefficients
// k1 k2 p1 p2 [k3 [k4 k5 k6]]. The image size is not in such files: it is given.
geom::Camera readKFile(std::istream& in, const std::string& source, int width, int height);

// Open3D's PinholeCameraIntrinsic JSON: width, height, and a column-major 3x3 intrinsic_matrix.
geom::Camera readOpen3dIntrinsic(std::istream& in, const std::string& source);

// Azure Kinect / Orbbec Femto Bolt, as the SDK's k4a_calibration_t is commonly dumped: per camera
//   {"width","height","intrinsics":{"cx","cy","fx","fy","k1".."k6","codx","cody","p2","p1"}} under
// "color_camera_calibration" / "depth_camera_calibration" (pixel units, OpenCV centre origin), or the
// device's raw calibration JSON ("CalibrationInformation" -> "Cameras": ModelParameters normalized by the
// sensor size with a corner origin, in the order cx cy fx fy k1..k6 codx cody p2 p1 metric_radius; Rt in
// metres). Either way p2 comes before p1: they are swapped here into OpenCV's order. A raw calibration is
// for the full sensor: a capture mode of another size must keep the sensor's aspect ratio (same-aspect
// scaling is applied), since the SDK's mode crops are not reproduced here.
RgbdCalibration readAzureKinect(std::istream& in, const std::string& source, int colorWidth = 0, int colorHeight = 0,
                                int depthWidth = 0, int depthHeight = 0);

// RealSense intrinsics as rs-enumerate-devices / pyrealsense dumps are usually saved:
//   {"color": {"width","height","fx","fy","ppx","ppy","model","coeffs":[k1 k2 p1 p2 k3]}, "depth": {...},
//    "depth_scale": metres per unit, "depth_to_color": {"rotation": 9 column-major, "translation": metres}}
RgbdCalibration readRealSense(std::istream& in, const std::string& source);

}  // namespace dm::io
