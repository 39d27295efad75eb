// area_integrate: the sum of a per-pixel float map (mm² per pixel) over the pixels of a region, with the
// pixel count and the bounding box. A region is the set of pixels whose 16-bit class bitmask intersects
// `class_mask` and, when `use_labels` is set, whose label equals `label_id` (a connected-component label
// raster). Paper 000 §2.6.2: area = Σ sx·sy over the mask; the same kernel sums the tilt-aware footprint map.
//
// Layout: images are row-major, pixel p = y * width + x. A dispatch covers the chunk of pixels
// [chunk_first, chunk_first + chunk_count) of the image; its buffers are bound at that chunk's offset so an
// image larger than the device's storage-buffer range is integrated in several dispatches.
// Each work group reduces AREA_ITEMS_PER_THREAD * local_size consecutive quads (4 pixels each, AREA_QUAD) of
// the chunk into one AreaPartial (per thread, then subgroup operations, then the subgroups in order); the
// host adds the partials in double, in group order. Deterministic on a given device. chunk_first is a
// multiple of 4, so a quad's map, raster and label words are 16-, 8- and 16-byte aligned.
// Map values that are not finite (NaN, ±inf: no measurement at that pixel) are left out of the sum and
// counted as invalid; they still count as region pixels and in the bounding box.
#ifndef DEFECTMAP_IFACE_AREA_INTEGRATE_H
#define DEFECTMAP_IFACE_AREA_INTEGRATE_H
#include "common.h"

DM_IFACE_BEGIN
DM_CONST uint AREA_BIND_MAP = 0u;       // float[pixels]: value per pixel (mm²)
DM_CONST uint AREA_BIND_RASTER = 1u;    // uint[(pixels+1)/2]: 16-bit class bitmasks, pixel 2k in the low half
DM_CONST uint AREA_BIND_LABELS = 2u;    // int[pixels]: region labels (any buffer when use_labels == 0)
DM_CONST uint AREA_BIND_PARTIALS = 3u;  // AreaPartial[groups]: one per work group, written
DM_CONST uint AREA_BINDING_COUNT = 4u;
DM_CONST uint AREA_LOCAL_SIZE_DEFAULT = 256u;
DM_CONST uint AREA_ITEMS_PER_THREAD = 64u;  // quads per thread
DM_CONST uint AREA_QUAD = 4u;               // pixels per quad

struct AreaParams {
  uint width;        // image width (pixels), for the bounding box
  uint chunk_first;  // linear index of the chunk's first pixel; a multiple of AREA_QUAD
  uint chunk_count;  // pixels in this chunk
  uint class_mask;   // a pixel is in the region when (bitmask & class_mask) != 0
  uint use_labels;   // 0: labels ignored; 1: also require label == label_id
  int label_id;
  uint groups_x;       // work groups per row of the dispatch grid (group = y * groups_x + x)
  uint partial_first;  // index of this chunk's first partial in the partials buffer
  float inv_width;     // 1 / width, to find a pixel's row without an integer division
};

// Per work group. Empty groups have count == 0, min = 0x7fffffff, max = -1.
struct AreaPartial {
  float sum;         // Σ finite map values over region pixels (float within the group)
  uint count;        // region pixels
  uint valid_count;  // region pixels with a finite map value
  uint pad;
  int min_x;
  int min_y;
  int max_x;
  int max_y;
};
DM_IFACE_END

#ifdef __cplusplus
#include <climits>
#include <span>

namespace dm::iface {
// Host view of one image's inputs (the wrapper uploads them; the reference reads them).
struct AreaImage {
  uint width = 0, height = 0;
  std::span<const float> map;             // width * height values, mm² per pixel
  std::span<const std::uint16_t> raster;  // width * height class bitmasks
  std::span<const std::int32_t> labels;   // empty, or width * height region labels
};
struct AreaQuery {
  std::uint16_t classMask = 0xffff;  // classes that make a pixel part of the region
  bool useLabel = false;             // also require labels[p] == label
  std::int32_t label = 0;
};
struct AreaResult {
  double sum = 0;                                            // Σ finite map values over the region
  std::uint64_t count = 0;                                   // region pixels
  std::uint64_t validCount = 0;                              // region pixels with a finite value
  int minX = INT_MAX, minY = INT_MAX, maxX = -1, maxY = -1;  // inclusive bounding box; empty: as here
  bool empty() const { return count == 0; }
};
}  // namespace dm::iface

static_assert(sizeof(dm::iface::AreaParams) <= dm::iface::MAX_PUSH_BYTES);
static_assert(sizeof(dm::iface::AreaParams) == 36);
static_assert(sizeof(dm::iface::AreaPartial) == 32);
#endif
#endif
