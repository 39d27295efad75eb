// project_vote: multi-view projection of 3D points into the views' defect masks (paper 000 §2.4).
// Work comes as tasks: each names one view of the batch and a run of consecutive points [first, first + count)
// that the caller's culling says the view may see (host/vote/cull.h; a task list that gives every view every
// point is the unculled result, and the tests hold the two equal). One work group per task; its threads stride
// over the task's points (consecutive threads read consecutive points), so the view's record is the same for
// the whole group. For each (point, view) the kernel adds to the point's counts: |J| when the view observes
// the point, the any-defect hit when its mask has a class bit at the projection, and per class the hit of that
// class. Counts are added with integer atomics, so the sums do not depend on the order of tasks or threads.
// Visibility: a point with an SfM track is observed by exactly the views in its track (the 2D-3D
// correspondence); a point without one (densified) is observed by a view when it is in front, projects inside
// the image, and the view's aligned depth there agrees with the point's depth within tol_abs + tol_rel * z (the
// first surface the ray hits, paper 002). Views with no depth map see untracked points by the frustum alone.
// A point whose normalized radius² exceeds the view's r2_max is not observed: beyond it the lens model's
// radial distortion folds back, and a point far outside the field of view would land inside the image.
// Pixel lookup: the projection (full-resolution OpenCV pixel coordinates) is scaled to the mask's and the
// depth map's resolution ((u + 0.5) * s - 0.5) and rounded to the nearest pixel; the image is [-0.5, W-0.5).
#ifndef DEFECTMAP_IFACE_PROJECT_VOTE_H
#define DEFECTMAP_IFACE_PROJECT_VOTE_H
#include "common.h"

DM_IFACE_BEGIN
DM_CONST uint PV_BIND_POINTS = 0u;         // vec4[N]: x, y, z (mm, world), w unused
DM_CONST uint PV_BIND_TRACK_OFFSETS = 1u;  // uint[N+1]: CSR offsets into track views (equal: no track)
DM_CONST uint PV_BIND_TRACK_VIEWS = 2u;    // uint[]: global view indices, ascending per point
DM_CONST uint PV_BIND_VIEWS = 3u;          // ViewRecord[batch]
DM_CONST uint PV_BIND_MASKS = 4u;  // uint[]: the batch's 16-bit class bitmasks, two per word, each view's at its offset
DM_CONST uint PV_BIND_DEPTHS = 5u;  // float[]: the batch's aligned depths (mm, 0 = none), each view's at its offset
DM_CONST uint PV_BIND_COUNTS = 6u;  // uint[N * PV_COUNTS]: accumulated (atomic adds)
DM_CONST uint PV_BIND_TASKS = 7u;   // VoteTask[task_count]
DM_CONST uint PV_BINDING_COUNT = 8u;
DM_CONST uint PV_CLASSES = 9u;
DM_CONST uint PV_COUNTS = 2u + PV_CLASSES;  // observations, any-defect hits, hits per class
DM_CONST uint PV_LOCAL_SIZE_DEFAULT = 128u;

struct ViewRecord {
  vec4 r0, r1, r2;  // rows of the world->camera rotation, translation (mm) in w
  vec4 intr;        // fx, fy, cx, cy of the full-resolution image
  vec4 dist0;       // k1 k2 p1 p2
  vec4 dist1;       // k3 k4 k5 k6
  uint image_width, image_height, mask_width, mask_height;
  uint depth_width, depth_height, mask_offset, depth_offset;  // offsets in words / floats; depth_width 0: no depth
  float tol_abs, tol_rel;                                     // depth-test tolerance (mm, fraction of z)
  uint global_index;  // the view's index in the whole sequence (what tracks refer to)
  float r2_max;       // largest (x/z)² + (y/z)² the lens model maps monotonically (geom::Camera::maxRadius2)
};

struct VoteTask {
  uint view;   // index into the batch's ViewRecords
  uint first;  // first point (index into the whole point array)
  uint count;  // points; 0 is a no-op (padding)
  uint tracked;  // set by the engine: 0 when none of the task's points has a track (no offsets read)
};

struct ProjectVoteParams {
  uint task_count;
  uint groups_x;
  uint point_base;  // index of the first point the point, offset and count bindings start at (chunking)
  uint pad;
};
DM_IFACE_END

#ifdef __cplusplus
static_assert(sizeof(dm::iface::ViewRecord) == 144);
static_assert(sizeof(dm::iface::VoteTask) == 16);
static_assert(sizeof(dm::iface::ProjectVoteParams) == 16);
#endif
#endif
