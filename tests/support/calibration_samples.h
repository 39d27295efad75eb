// Calibration files as the devices' tools write them, shared by the importer tests and the fuzz loops.
#pragma once

namespace dm::test {

// Azure Kinect / Femto Bolt SDK calibration struct (pixels, OpenCV centre origin; p2 stored before p1; mm).
inline constexpr const char* kAzureKinectCalibration = R"({
    "color_camera_calibration": {"width": 1920, "height": 1080, "intrinsics": {"parameters":
      {"cx": 955.1, "cy": 548.2, "fx": 910.5, "fy": 910.1, "k1": 0.08, "k2": -0.05, "k3": 0.01, "k4": 0.002,
       "k5": 0.003, "k6": 0.004, "codx": 0, "cody": 0, "p2": 0.0007, "p1": -0.0003}}},
    "depth_camera_calibration": {"width": 640, "height": 576, "intrinsics": {"parameters":
      {"cx": 320.4, "cy": 335.7, "fx": 504.2, "fy": 504.3, "k1": 5.1, "k2": 3.2, "k3": 0.16, "k4": 5.4,
       "k5": 4.8, "k6": 0.87, "codx": 0, "cody": 0, "p2": 0.00004, "p1": -0.00009}}},
    "depth_to_color": {"rotation": [1,0,0, 0,0.9945,-0.1045, 0,0.1045,0.9945], "translation": [-32.1, -1.9, 3.8]}})";

// RealSense intrinsics and extrinsics (column-major rotation, metres; depth scale in m per unit).
inline constexpr const char* kRealSenseCalibration = R"({
    "color": {"width": 1280, "height": 720, "fx": 910, "fy": 909, "ppx": 640.2, "ppy": 361.1, "model": "brown_conrady",
              "coeffs": [0.1, -0.2, 0.001, 0.002, 0.05]},
    "depth": {"width": 848, "height": 480, "fx": 425, "fy": 425, "ppx": 424, "ppy": 240, "model": "brown_conrady",
              "coeffs": [0,0,0,0,0]},
    "depth_scale": 0.001,
    "depth_to_color": {"rotation": [0.99, 0.1411, 0, -0.1411, 0.99, 0, 0, 0, 1], "translation": [0.015, 0, 0.0002]}})";

}  // namespace dm::test
