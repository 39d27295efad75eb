// Reference twin of depth_warp (shaders/iface/depth_warp.h): the same three steps in plain C++. The raster
// and resolve steps make the same integer decisions as the shaders, so given the same vertices the winners
// are identical; projection and interpolated depths agree within float rounding.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "iface/depth_warp.h"

namespace dm::ref {

using iface::vec2;
using iface::vec4;

std::vector<vec4> depthProject(const iface::DepthProjectParams& p, std::span<const std::uint16_t> depth,
                               std::span<const vec2> rays);

struct DepthRasterResult {
  std::vector<std::uint32_t> winner;  // triangle index per output pixel, DW_NONE where none won
  std::vector<float> depth;           // mm, 0 = invalid
};
// Both raster passes and the resolve. `p.pass` is ignored.
DepthRasterResult depthRaster(const iface::DepthRasterParams& p, std::span<const vec4> verts);

}  // namespace dm::ref
