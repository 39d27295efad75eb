#include "calibration.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "format_error.h"
#include "json_int.h"

namespace dm::io {

using nlohmann::json;

namespace {

json parseJson(std::istream& in, const std::string& source) {
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw formatError(source, "", std::string("not valid JSON (") + e.what() + ")");
  }
}

double number(const json& j, const char* key, const std::string& source, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number())
    throw formatError(source, where, std::string("missing number '") + key + "'");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw formatError(source, where, std::string("'") + key + "' is not finite");
  return v;
}

// An image side in pixels (a cast of anything else to int is undefined).
int side(const json& j, const char* key, const std::string& source, const std::string& where) {
  number(j, key, source, where);  // present and finite
  const auto v = imageSide(j[key]);
  if (!v) throw formatError(source, where, std::string("'") + key + "' must be a whole number of pixels from 1 to 65535");
  return *v;
}

const json& member(const json& j, const char* key, const std::string& source, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) throw formatError(source, where, std::string("missing '") + key + "'");
  return j[key];
}

std::vector<double> numbers(const json& j, std::size_t n, const std::string& source, const std::string& where) {
  if (!j.is_array() || j.size() != n)
    throw formatError(source, where, "expected an array of " + std::to_string(n) + " numbers");
  std::vector<double> v;
  for (const auto& x : j) {
    if (!x.is_number()) throw formatError(source, where, "expected numbers");
    v.push_back(x.get<double>());
  }
  return v;
}

geom::Camera checked(geom::Camera c, const std::string& source) {
  c.check(source);
  return c;
}

// k4a order k1..k6, codx, cody, p2, p1 -> OpenCV k1 k2 p1 p2 k3 k4 k5 k6.
void k4aDistortion(geom::Camera& c, double k1, double k2, double k3, double k4, double k5, double k6, double p2,
                   double p1) {
  c.dist = {k1, k2, p1, p2, k3, k4, k5, k6};
}

geom::Camera k4aStructCamera(const json& cam, const std::string& source, const std::string& where) {
  const json& in = member(cam, "intrinsics", source, where);
  const json& p = in.contains("parameters") ? in["parameters"] : in;
  geom::Camera c;
  c.width = side(cam, "width", source, where);
  c.height = side(cam, "height", source, where);
  c.cx = number(p, "cx", source, where);
  c.cy = number(p, "cy", source, where);
  c.fx = number(p, "fx", source, where);
  c.fy = number(p, "fy", source, where);
  k4aDistortion(c, number(p, "k1", source, where), number(p, "k2", source, where), number(p, "k3", source, where),
                number(p, "k4", source, where), number(p, "k5", source, where), number(p, "k6", source, where),
                number(p, "p2", source, where), number(p, "p1", source, where));
  return checked(c, source + ": " + where);
}

geom::Pose rotationTranslation(const std::vector<double>& r, const std::vector<double>& t, double toMm, bool columnMajor) {
  geom::Pose p;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) p.R(i, k) = columnMajor ? r[k * 3 + i] : r[i * 3 + k];
  p.t = Eigen::Vector3d(t[0], t[1], t[2]) * toMm;
  return p;
}

void checkRotation(const geom::Pose& p, const std::string& source, const std::string& where) {
  const double err = (p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).norm();
  if (!(err < 1e-4) || !(p.R.determinant() > 0)) throw formatError(source, where, "rotation is not a rotation matrix");
}

// Raw k4a calibration (normalized, corner origin) for a capture of width x height.
geom::Camera k4aRawCamera(const json& cam, const std::string& source, int width, int height) {
  const std::string where = "camera " + (cam.contains("Location") ? cam["Location"].dump() : std::string("?"));
  const int sw = side(cam, "SensorWidth", source, where);
  const int sh = side(cam, "SensorHeight", source, where);
  const json& intr = member(cam, "Intrinsics", source, where);
  const auto p = numbers(member(intr, "ModelParameters", source, where), 15, source, where + " ModelParameters");
  if (width == 0) width = sw;
  if (height == 0) height = sh;
  if (std::abs(double(width) / height - double(sw) / sh) > 1e-3)
    throw formatError(source, where,
                      "capture size " + std::to_string(width) + "x" + std::to_string(height) +
                          " has another aspect ratio than the sensor's " + std::to_string(sw) + "x" +
                          std::to_string(sh) + " (a cropped mode): give that mode's calibration in pixels instead");
  geom::Camera c;
  c.width = width;
  c.height = height;
  c.cx = p[0] * width - 0.5;
  c.cy = p[1] * height - 0.5;
  c.fx = p[2] * width;
  c.fy = p[3] * height;
  k4aDistortion(c, p[4], p[5], p[6], p[7], p[8], p[9], p[12], p[13]);
  return checked(c, source + ": " + where);
}

}  // namespace

geom::Camera readKFile(std::istream& in, const std::string& source, int width, int height) {
  std::vector<double> v;
  std::string tok;
  while (in >> tok) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(tok, &used);
    } catch (...) {
      used = 0;
    }
    if (used != tok.size() || !std::isfinite(x))
      throw formatError(source, "value " + std::to_string(v.size() + 1), "expected a number, got '" + tok + "'");
    v.push_back(x);
  }
  if (v.size() < 9 || (v.size() > 9 && v.size() != 13 && v.size() != 14 && v.size() != 17))
    throw formatError(source, "", "expected a 3x3 K (9 numbers) and optionally 4, 5 or 8 distortion coefficients, got " +
                                      std::to_string(v.size()) + " numbers");
  if (v[1] != 0 || v[3] != 0 || v[6] != 0 || v[7] != 0 || v[8] != 1)
    throw formatError(source, "", "K must be [fx 0 cx; 0 fy cy; 0 0 1] (skew and a non-unit last row are not supported)");
  geom::Camera c;
  c.width = width;
  c.height = height;
  c.fx = v[0];
  c.cx = v[2];
  c.fy = v[4];
  c.cy = v[5];
  for (std::size_t i = 9; i < v.size(); ++i) c.dist[i - 9] = v[i];
  return checked(c, source);
}

geom::Camera readOpen3dIntrinsic(std::istream& in, const std::string& source) {
  const json j = parseJson(in, source);
  const auto m = numbers(member(j, "intrinsic_matrix", source, ""), 9, source, "intrinsic_matrix");
  geom::Camera c;
  c.width = side(j, "width", source, "");
  c.height = side(j, "height", source, "");
  c.fx = m[0];
  c.fy = m[4];
  c.cx = m[6];
  c.cy = m[7];
  return checked(c, source);
}

RgbdCalibration readAzureKinect(std::istream& in, const std::string& source, int cw, int ch, int dw, int dh) {
  const json j = parseJson(in, source);
  RgbdCalibration out;
  if (j.contains("CalibrationInformation")) {
    const json& cams = member(j["CalibrationInformation"], "Cameras", source, "CalibrationInformation");
    const json *color = nullptr, *depth = nullptr;
    for (const auto& c : cams) {
      const std::string loc = c.value("Location", "");
      if (loc == "CALIBRATION_CameraLocationPV0") color = &c;
      if (loc == "CALIBRATION_CameraLocationD0") depth = &c;
    }
    if (!color || !depth)
      throw formatError(source, "Cameras", "needs CALIBRATION_CameraLocationPV0 (colour) and CALIBRATION_CameraLocationD0 (depth)");
    out.rgb = k4aRawCamera(*color, source, cw, ch);
    out.depth = k4aRawCamera(*depth, source, dw, dh);
    // Each camera's Rt maps the depth camera's frame (the reference, D0) into that camera's frame.
    auto rt = [&](const json& c, const char* what) {
      const json& r = member(c, "Rt", source, what);
      return rotationTranslation(numbers(member(r, "Rotation", source, what), 9, source, what),
                                 numbers(member(r, "Translation", source, what), 3, source, what), 1000.0, false);
    };
    const geom::Pose colorFromRef = rt(*color, "PV0 Rt"), depthFromRef = rt(*depth, "D0 Rt");
    out.depthToRgb = colorFromRef * depthFromRef.inverse();
  } else {
    const json& color = member(j, "color_camera_calibration", source, "");
    const json& depth = member(j, "depth_camera_calibration", source, "");
    out.rgb = k4aStructCamera(color, source, "color_camera_calibration");
    out.depth = k4aStructCamera(depth, source, "depth_camera_calibration");
    // The SDK's extrinsics[DEPTH][COLOR]: rotation row-major, translation in mm.
    const json& ex = member(j, "depth_to_color", source, "");
    out.depthToRgb = rotationTranslation(numbers(member(ex, "rotation", source, "depth_to_color"), 9, source, "depth_to_color"),
                                         numbers(member(ex, "translation", source, "depth_to_color"), 3, source, "depth_to_color"),
                                         1.0, false);
  }
  checkRotation(out.depthToRgb, source, "depth to colour extrinsics");
  out.depthScaleMm = 1.0;
  return out;
}

RgbdCalibration readRealSense(std::istream& in, const std::string& source) {
  const json j = parseJson(in, source);
  auto cam = [&](const char* key) {
    const json& c = member(j, key, source, "");
    geom::Camera g;
    g.width = side(c, "width", source, key);
    g.height = side(c, "height", source, key);
    g.fx = number(c, "fx", source, key);
    g.fy = number(c, "fy", source, key);
    g.cx = number(c, "ppx", source, key);
    g.cy = number(c, "ppy", source, key);
    const std::string model = c.value("model", "brown_conrady");
    const auto k = numbers(member(c, "coeffs", source, key), 5, source, std::string(key) + " coeffs");
    if (model == "brown_conrady" || model == "none" || model == "RS2_DISTORTION_BROWN_CONRADY" ||
        model == "RS2_DISTORTION_NONE")
      g.dist = {k[0], k[1], k[2], k[3], k[4], 0, 0, 0};
    else if (k[0] != 0 || k[1] != 0 || k[2] != 0 || k[3] != 0 || k[4] != 0)
      throw formatError(source, key, "distortion model '" + model + "' is not OpenCV's (only brown_conrady is supported)");
    return checked(g, source + ": " + key);
  };
  RgbdCalibration out;
  out.rgb = cam("color");
  out.depth = cam("depth");
  const double scale = number(j, "depth_scale", source, "");
  if (!(scale > 0 && scale < 1)) throw formatError(source, "depth_scale", "expected metres per unit, e.g. 0.001");
  out.depthScaleMm = scale * 1000.0;
  const json& ex = member(j, "depth_to_color", source, "");
  out.depthToRgb = rotationTranslation(numbers(member(ex, "rotation", source, "depth_to_color"), 9, source, "depth_to_color"),
                                       numbers(member(ex, "translation", source, "depth_to_color"), 3, source, "depth_to_color"),
                                       1000.0, true);  // rs2_extrinsics: column-major rotation, metres
  checkRotation(out.depthToRgb, source, "depth_to_color");
  return out;
}

}  // namespace dm::io
