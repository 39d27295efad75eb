// depth_warp: depth from the depth camera re-rendered in the RGB camera's geometry (paper 000 §2.3).
//
// Three dispatches (raster in one pass where the device has 64-bit buffer atomics, else two):
//   project  one thread per depth pixel: undistorted ray (host-precomputed map) * depth -> depth-camera
//            point -> R, t -> RGB camera frame -> RGB pixel with distortion. Writes a vertex (u, v, z, ok).
//   raster   one thread per triangle of the depth image's mesh (each quad of four neighbouring depth pixels
//            gives two triangles; a quad spanning a depth discontinuity, or with an invalid or behind-camera
//            vertex, or larger than DW_MAX_TRIANGLE_PX, is refused: no depth is invented across an edge).
//            Vertices are snapped to 1/DW_SUBPIXEL pixel and covered pixel centres found with integer edge
//            functions and the top-left rule, so a watertight mesh covers each pixel once. The winner of a
//            pixel is the covering triangle of least key (the bits of its nearest vertex depth: positive
//            floats order as uints), and among equal keys the least triangle index (deterministic ties).
//            depth_warp_raster64: one pass, atomicMin of the 64-bit (key << 32 | triangle).
//            depth_warp_raster: pass 1 atomicMin of the key; pass 2, where the key won, of the triangle.
//            Each drawn triangle also writes its plane: 1/z (affine on a plane) as a function of the
//            pixel centre, from the barycentrics of the unsnapped vertex positions.
//   resolve  one thread per quad of four RGB pixels (of the flat image): depth of each pixel from its
//            winning triangle's plane; 0 where no triangle won.
// Given the same vertices, coverage and winners are exact integer decisions, identical on every device and in
// the reference; only the interpolated depth is float.
#ifndef DEFECTMAP_IFACE_DEPTH_WARP_H
#define DEFECTMAP_IFACE_DEPTH_WARP_H
#include "common.h"

DM_IFACE_BEGIN
// project
DM_CONST uint DWP_BIND_DEPTH = 0u;  // uint[(n+1)/2]: 16-bit depth units, pixel 2k in the low half
DM_CONST uint DWP_BIND_RAYS = 1u;   // vec2[n]: undistorted normalized ray (x, y) per depth pixel; NaN = none
DM_CONST uint DWP_BIND_VERTS = 2u;  // vec4[n]: (u, v, z mm, 1 valid / 0 invalid) in the output RGB image
DM_CONST uint DWP_BINDING_COUNT = 3u;
// raster
DM_CONST uint DWR_BIND_VERTS = 0u;   // vec4[n]
DM_CONST uint DWR_BIND_KEYS = 1u;    // uint[W*H]: pass 1 z-keys; raster64: uint64[W*H] key << 32 | triangle
DM_CONST uint DWR_BIND_PLANES = 2u;  // vec4[triangles]: each drawn triangle's 1/z plane (depth_plane), pass 1
DM_CONST uint DWR_BIND_WINNER = 3u;  // uint[W*H]: pass 2 triangle index (two-pass raster only)
DM_CONST uint DWR_BINDING_COUNT = 4u;  // raster64: 3
// (every z-buffer entry starts all ones: DW_NONE, or DW_NONE in both words)
// resolve
DM_CONST uint DWV_BIND_PLANES = 0u;  // vec4[triangles]
DM_CONST uint DWV_BIND_WINNER = 1u;  // uint[W*H * winner_words]: triangle index in the first word
DM_CONST uint DWV_BIND_DEPTH = 2u;   // float[W*H]: aligned depth (mm), 0 = invalid
DM_CONST uint DWV_BINDING_COUNT = 3u;

DM_CONST uint DW_LOCAL_SIZE_DEFAULT = 128u;
DM_CONST int DW_SUBPIXEL_BITS = 4;
DM_CONST int DW_SUBPIXEL = 1 << DW_SUBPIXEL_BITS;  // vertex snapping: 1/16 pixel
DM_CONST float DW_MAX_COORD = 1.0e6;               // vertices projected farther out than this are refused
DM_CONST int DW_MAX_TRIANGLE_PX = 256;             // a triangle's box wider or taller than this is refused
DM_CONST uint DW_NONE = 0xffffffffu;

struct DepthProjectParams {
  vec4 r0, r1, r2;  // rows of R (depth -> RGB), w unused
  vec4 t;           // translation (mm), w = depth scale (mm per depth unit)
  vec4 intr;        // output RGB camera fx, fy, cx, cy (OpenCV pixel centres)
  vec4 dist0;       // k1 k2 p1 p2
  vec4 dist1;       // k3 k4 k5 k6
  uint depth_width, depth_height, out_width, out_height;
};

struct DepthRasterParams {
  uint depth_width, depth_height, out_width, out_height;
  float edge_abs_mm;  // a triangle whose depths spread more than edge_abs_mm + edge_rel * nearest is refused
  float edge_rel;
  uint pass;  // 1: keys, 2: winners
  uint groups_x;
};

struct DepthResolveParams {
  uint depth_width, out_width, out_height, groups_x;
  uint winner_words;  // 1: the two-pass raster's uint winners; 2: raster64's 64-bit entries
};
DM_IFACE_END

#ifdef __cplusplus
static_assert(sizeof(dm::iface::DepthProjectParams) <= dm::iface::MAX_PUSH_BYTES);
static_assert(sizeof(dm::iface::DepthProjectParams) == 128);
static_assert(sizeof(dm::iface::DepthRasterParams) == 32);
#endif
#endif
