// Pieces the COLMAP text and binary readers and writers share (colmap_model.cpp, colmap_text.cpp,
// colmap_binary.cpp); not part of the interface.
#pragma once
#include <array>
#include <functional>
#include <string>

#include "colmap_model.h"
#include "format_error.h"

namespace dm::io::detail {

// COLMAP's unit quaternion (w, x, y, z) of a rotation, w >= 0.
std::array<double, 4> quatOf(const geom::Pose& p);
// Model name, parameter count and image size of a camera; throws err(what) when one is wrong.
void checkCameraFields(const ColmapCamera& c, const std::function<FormatError(const std::string&)>& err);

}  // namespace dm::io::detail
