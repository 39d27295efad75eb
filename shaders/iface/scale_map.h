// scale_map: per RGB pixel, from the aligned depth d (mm): sx = d / fx and sy = d / fy (mm per pixel, paper
// 000 §2.3), and the tilt-aware area (mm²) of the pixel's footprint on the surface (paper 001's organized-mesh
// area): with P = d * (x, y, 1) the back-projected point of the pixel's undistorted ray, the surface normal n
// from the cross product of chords P(+step) - P(-step) along u and v (one-sided at the image border or where
// one neighbour is missing), and the footprint on that tangent plane d² |J| / |n . (x, y, 1)|, |J| the area
// of the pixel in normalized coordinates: 1 / (fx fy) for a pinhole, and with lens distortion (`distorted`)
// the determinant of the ray map's Jacobian d(x, y)/d(u, v), by differences of the rays over +-step (one-sided
// at the border). Chords of a plane lie in it, so the normal, and the area, are exact on planes whatever the
// step. Invalid: NaN (sx, sy where d = 0; the area also where a needed neighbour is missing or lies across a
// depth edge, or no ray neighbour gives the Jacobian).
#ifndef DEFECTMAP_IFACE_SCALE_MAP_H
#define DEFECTMAP_IFACE_SCALE_MAP_H
#include "common.h"

DM_IFACE_BEGIN
DM_CONST uint SM_BIND_DEPTH = 0u;  // float[W*H]: aligned depth (mm), 0 = invalid
DM_CONST uint SM_BIND_RAYS = 1u;   // vec2[W*H]: undistorted normalized ray per pixel
DM_CONST uint SM_BIND_SX = 2u;     // float[W*H]
DM_CONST uint SM_BIND_SY = 3u;     // float[W*H]
DM_CONST uint SM_BIND_AREA = 4u;   // float[W*H]
DM_CONST uint SM_BINDING_COUNT = 5u;
DM_CONST uint SM_LOCAL_SIZE_DEFAULT = 128u;
// Each thread computes a block of one lattice of pixels `step` apart (see scale_map.comp): this many
// lattice columns (the shader's row is written for 4) by rows. Where the width and the step are multiples of 4
// it takes a block of quads (four pixels side by side) step / 4 quads apart instead, SM_QUAD_COLS by
// quad_rows (at most SM_QUAD_ROWS_MAX).
DM_CONST uint SM_BLOCK_COLS = 4u;
DM_CONST uint SM_BLOCK_ROWS = 16u;
DM_CONST uint SM_QUAD_COLS = 4u;       // quad columns of a quad-walk block
DM_CONST uint SM_QUAD_ROWS_MAX = 12u;  // its rows at most: the engine spreads the lattice's rows evenly over blocks

struct ScaleMapParams {
  uint width, height;
  float fx, fy;       // of the (possibly scaled) RGB camera the depth is aligned to
  float edge_abs_mm;  // a neighbour farther than edge_abs_mm + edge_rel * d in depth is across an edge
  float edge_rel;
  uint groups_x;
  uint step;  // differences over +-step pixels (>= 1): a baseline spanning the depth camera's
              // pixel keeps its quantization out of the surface's tilt
  uint distorted;  // 0: pinhole rays (|J| = 1 / (fx fy) exactly); 1: |J| from the ray map
  uint quads;      // set by the engine: 1 walks quads of 4 pixels (width a multiple of 4), 0 the lattice
  uint quad_rows;  // set by the engine: rows of a quad-walk block (<= SM_QUAD_ROWS_MAX)
};
DM_IFACE_END

#ifdef __cplusplus
static_assert(sizeof(dm::iface::ScaleMapParams) == 44);
#endif
#endif
