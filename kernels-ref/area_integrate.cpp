#include "area_integrate.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace dm::ref {

namespace {
// Same test as the shader: exponent bits all ones means NaN or ±inf.
bool finite(float v) {
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return (bits & 0x7f800000u) != 0x7f800000u;
}
}  // namespace

void checkAreaImage(const AreaImage& im) {
  const std::size_t n = static_cast<std::size_t>(im.width) * im.height;
  auto fail = [&](const char* what, std::size_t got) {
    throw std::invalid_argument(std::string("area_integrate: ") + what + " has " + std::to_string(got) +
                                " values, expected width*height = " + std::to_string(im.width) + "*" +
                                std::to_string(im.height) + " = " + std::to_string(n));
  };
  if (im.map.size() != n) fail("the area map", im.map.size());
  if (im.raster.size() != n) fail("the class raster", im.raster.size());
  if (!im.labels.empty() && im.labels.size() != n) fail("the label raster", im.labels.size());
}

AreaResult areaIntegrate(const AreaImage& im, const AreaQuery& q) {
  checkAreaImage(im);
  if (q.useLabel && im.labels.empty())
    throw std::invalid_argument("area_integrate: a label was asked for but no label raster given");
  AreaResult r;
  for (std::uint32_t y = 0; y < im.height; ++y) {
    for (std::uint32_t x = 0; x < im.width; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * im.width + x;
      if (!(im.raster[p] & q.classMask)) continue;
      if (q.useLabel && im.labels[p] != q.label) continue;
      ++r.count;
      r.minX = std::min<int>(r.minX, x);
      r.minY = std::min<int>(r.minY, y);
      r.maxX = std::max<int>(r.maxX, x);
      r.maxY = std::max<int>(r.maxY, y);
      if (finite(im.map[p])) {
        r.sum += im.map[p];
        ++r.validCount;
      }
    }
  }
  return r;
}

double areaAbsSum(const AreaImage& im, const AreaQuery& q) {
  checkAreaImage(im);
  double s = 0;
  for (std::size_t p = 0; p < im.map.size(); ++p)
    if ((im.raster[p] & q.classMask) && (!q.useLabel || im.labels[p] == q.label) && finite(im.map[p]))
      s += std::abs(im.map[p]);
  return s;
}

}  // namespace dm::ref
