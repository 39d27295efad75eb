// Reference twin of the area_integrate kernel (shaders/iface/area_integrate.h): a plain loop over the
// pixels, accumulating in double. Built with -ffp-contract=off so it is the same on every compiler.
#pragma once
#include "iface/area_integrate.h"

namespace dm::ref {

using iface::AreaImage;
using iface::AreaQuery;
using iface::AreaResult;

// Throws std::invalid_argument naming the mismatch when the spans do not match width * height.
void checkAreaImage(const AreaImage& image);

AreaResult areaIntegrate(const AreaImage& image, const AreaQuery& query);

// Σ|value| over the region's finite values: the scale of the GPU sum's stated tolerance (see
// engine/kernels/area_integrate.h, tolerance = sumTolerance() * areaAbsSum).
double areaAbsSum(const AreaImage& image, const AreaQuery& query);

}  // namespace dm::ref
