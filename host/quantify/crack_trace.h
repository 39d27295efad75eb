// A crack's trace on its surface, fused over every view that detected it (paper 000 measures a crack in one
// image; a long crack rarely fits whole in one, and the voted points miss the parts fewer than half the views
// detect). Each view's region of the crack (the mask components its points hit, the pixels nearer its points
// than another crack's) is laid on the crack's plane as cells; a cell is the crack's where at least `tau` of the
// views that detected the crack and see that cell have it, so a crack no view sees whole, or whose best view holds
// a piece, is traced whole, and what one view's mask adds alone (a stroke beside it, a jittered outline) is voted
// out. A view whose part is only a patch (where another crack crosses this one) did not detect this crack and
// does not vote against the rest of it. Its length is the trace's skeleton's, smoothed as the image skeletons are.
// Touching traces (a crack and its branch, a crossing) are measured together: crack_network.h.
#pragma once
#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <opencv2/core.hpp>
#include <span>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"
#include "iface/common.h"

namespace dm::quantify {

struct TracePlane {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // world (mm)
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY(), normal = Eigen::Vector3d::UnitZ();
};

// The plane of a crack's points: their centroid, `axes` their principal directions (largest first) with `extent`
// their spread along each, and for the normal the least axis where the points spread twice as far across the crack
// as off the surface, else whichever of the two minor axes lies nearer `towardCameras` (the mean direction from the
// crack to the cameras that see it): a straight crack's points are a band a few mm wide, and its width and the
// depth noise can rank either axis first.
TracePlane tracePlane(const Eigen::Vector3d& centroid, const Eigen::Matrix3d& axes, const Eigen::Vector3d& extent,
                      const Eigen::Vector3d& towardCameras);

struct TraceEnd {
  Eigen::Vector3d at = Eigen::Vector3d::Zero();       // the skeleton's end (world mm)
  Eigen::Vector3d outward = Eigen::Vector3d::Zero();  // the trace's direction there, leaving it (unit)
  double radiusMm = 0;                                // the band's half-width there (added to the length)
  bool inSight = true;  // a view that detected the crack saw past it, clear of defects (CrackTrace::seesPast); false: the
                        // crack may run on
};

struct TraceLength {
  double length = 0;     // along the trace's skeleton (mm)
  double endToEnd = 0;   // between its farthest free ends (mm)
  double widthMm = 0;    // the trace's median width across (the masks' agreed width, not the crack's)
  double cellMm = 0;
  int views = 0;         // views that added a part
  int cells = 0;         // cells kept
  int pieces = 0;        // connected pieces of the trace
  std::vector<TraceEnd> ends;  // the measured chains' free ends
  std::vector<Eigen::Vector3d> line;  // the measured chains' smoothed points, about every mm (world mm)
};
// The largest distance between two of the ends (mm): a trace's endToEnd.
double farthestApart(const std::vector<TraceEnd>& ends);

// Two traces whose ends meet (they touch facing each other, or face each other across at most `gapMm`) and where
// no third arm leaves the meeting point: one crack measured in two pieces, its instances split where their points
// stop. (Where a third arm leaves, the two are a crack and its branch, or the halves of a crack a branch starts
// from, split by the clustering at the junction.)
bool tracesJoin(const TraceLength& a, const TraceLength& b, double gapMm = 50);
// One trace of pieces that join: their lengths, less the joined ends' radii, plus the gaps between them; the
// end-to-end length between the farthest free ends left.
TraceLength joinTraces(const std::vector<const TraceLength*>& pieces);

struct TraceCell {
  std::int64_t key = 0;    // the cell on the trace's plane
  int hits = 0, seen = 0;  // views that have it, views that see it
  Eigen::Vector3d world = Eigen::Vector3d::Zero();  // its centre (mm)
};

class CrackTrace {
 public:
  // `cellMm`: the raster's cell edge on the surface (about a pixel's footprint there). `line`: a crack's trace, where
  // a view whose part is a patch about as long as it is wide (under kPatchRatio) did not see the crack as a crack
  // (it holds another crack's mask where the two cross, or a speck) and votes only for the cells it has, not against
  // the rest, while any view holds a stretch; false: an area's extent, where every view's part is a patch.
  CrackTrace(const TracePlane& plane, double cellMm, bool line = true);
  static constexpr double kPatchRatio = 3;

  // One view's part of the crack. `region`: CV_8U, non-zero on the crack's pixels, the camera's size; `depth`: the
  // aligned depth there (mm, 0 = none, row-major; empty for a view without depth); `rays`: the camera's undistorted
  // ray per pixel (NaN = none).
  // A pixel is laid where its ray meets the plane, unless its depth puts it on another surface.
  // `defectBlocks`: where the view's masks hold any defect (defectBlocks below; empty: none known), for a crack's
  // seesPast; an area's trace does not keep it.
  void addView(int frame, const cv::Mat& region, std::span<const float> depth, std::span<const iface::vec2> rays,
               const geom::Camera& camera, const geom::Pose& pose, const cv::Mat& defectBlocks = cv::Mat());
  // A view's class bitmasks (CV_16U, the camera's size) as blocks of about a 240th of its width, non-zero where a
  // block holds a defect pixel: made once per view, shared by every crack laid from it.
  static cv::Mat defectBlocks(const cv::Mat& classes, const geom::Camera& camera);

  // The trace measured alone, as a network of one (measureNetwork): the strokes `own` (the crack's points, world mm)
  // lie along, and those that continue them where they end at a junction (every stroke when `own` is empty or on
  // none).
  TraceLength measure(double tau = 0.5, const std::vector<Eigen::Vector3f>& own = {}) const;
  // The cells kept, with their votes.
  std::vector<TraceCell> keptCells(double tau) const;
  // Cells no longer the crack's whatever the views say (another crack's, settled by whose views have it more).
  void exclude(std::vector<std::int64_t> keys);
  // The kept cells' area (mm²) as an area defect's extent: their count less half a cell round their outline (a cell
  // is laid where a region's pixel falls in it, so the cells' edge lies on average half a cell outside the region's).
  double keptArea(double tau) const;
  // The share of the cells just outside the kept ones (round the outline and its holes) that no view sees clear of
  // its image border (seesPast's margin, depth permitting): where every view that detected an area defect stops at
  // its border, nothing says where the defect ends, and its area is a lower bound. 0 when nothing is kept.
  double unseenOutline(double tau) const;
  // The kept cells as a raster (CV_8U, 255 kept), its cell (0, 0) at plane coordinates (u0, v0) (mm).
  cv::Mat kept(double tau, double& u0, double& v0) const;

  // The kept cells' centres (world mm), every `step`-th cell along each axis: what the trace is, to look for it in
  // the views that did not see the crack's points.
  std::vector<Eigen::Vector3f> keptPoints(double tau, int step = 1) const;
  bool hasFrame(int frame) const;
  // Whether a view that added a part sees `world` (depth permitting) clear of its image border (kPastEndMarginPx, or
  // kPastEndMarginShare of the image's shorter side) and holds no defect there (no class of its masks in the block of
  // about a 240th of the image's width that holds it): tested kPastEndMm beyond a free end, whether the crack was seen to stop there. A view whose
  // mask goes on past the end (more of this crack, given to a crack it meets, or another class where the detector
  // confused the two) did not see it stop.
  bool seesPast(const Eigen::Vector3d& world) const;
  static constexpr double kPastEndMm = 10, kPastEndMarginPx = 8, kPastEndMarginShare = 0.02;
  int views() const { return static_cast<int>(views_.size()); }
  const TracePlane& plane() const { return plane_; }
  double cellMm() const { return cell_; }

 private:
  struct View {
    int frame = -1;
    geom::Camera camera;
    geom::Pose pose;
    double maxRadius2 = 0;  // the lens model's monotonic radius (geom::Camera::maxRadius2, costly to find)
    cv::Mat coarseDepth;  // CV_32F, every `stride`-th pixel's depth, for the test that a cell is in sight
    cv::Mat coarseDefect;  // defectBlocks of the view, for a crack (empty: none known)
    int stride = 1;
    std::vector<std::int64_t> cells;  // sorted keys of the cells its region covers
    bool patch = false;  // its cells are under kPatchRatio times as long as they are wide
  };
  bool sees(const View& v, const Eigen::Vector3d& world, double marginPx = 2) const;
  static int coarseStride(const geom::Camera& cam) { return std::max(1, cam.width / 240); }
  // The world point at plane coordinates (u, v) (mm).
  Eigen::Vector3d onPlane(double u, double v) const { return plane_.origin + u * plane_.u + v * plane_.v; }

  TracePlane plane_;
  double cell_;
  bool line_;
  std::vector<View> views_;
  std::vector<std::int64_t> excluded_;  // sorted
};

}  // namespace dm::quantify
