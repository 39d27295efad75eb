// A crack's trace fused over views (quantify/crack_trace.h), on a wall drawn analytically: a meandering crack
// longer than any view holds, each view's region the crack's projection drawn 9 px wide (as a segmentation model's
// mask is), the depth the wall's. The test's own geometry, not the renderer's: the trace must find the crack's
// length on the wall from the pieces, vote out what one view's mask adds alone, leave a crossing crack that no
// instance claims out of the length, and tell a crack cut in two from a crack and its branch.
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <algorithm>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <random>

#include "cluster/instances.h"
#include "geom/pose.h"
#include "quantify/crack_network.h"
#include "quantify/crack_trace.h"
#include "scale/align.h"

using namespace dm;
using Eigen::Vector3d;

namespace {

using Polyline = std::vector<Vector3d>;

// The crack's y at x on the wall: meandering 25 mm either side, wiggling 6 mm.
double crackY(double x) { return 25 * std::sin(x / 90.0) + 6 * std::sin(x / 17.0); }

// The crack: x from -350 to 350 mm on the wall z = 0.
Polyline crackLine(double x0 = -350, double x1 = 350) {
  Polyline p;
  for (double x = x0; x <= x1 + 1e-9; x += 1) p.emplace_back(x, crackY(x), 0);
  return p;
}
double lengthOf(const Polyline& p) {
  double l = 0;
  for (std::size_t i = 1; i < p.size(); ++i) l += (p[i] - p[i - 1]).norm();
  return l;
}

struct View {
  geom::Pose pose;
  std::vector<float> depth;
};

struct Rig {
  geom::Camera cam;
  std::vector<iface::vec2> rays;
  std::vector<View> views;
};

// Views 400 mm from the wall (a 480 mm wide field), centred along the crack, turned by `tilts` about the vertical.
Rig rig(const std::vector<double>& centres, const std::vector<double>& tilts) {
  Rig r;
  r.cam.width = 960, r.cam.height = 540;
  r.cam.fx = r.cam.fy = 800, r.cam.cx = 479.5, r.cam.cy = 269.5;
  r.cam.dist = {0.05, -0.02, 0, 0, 0, 0, 0, 0};
  r.rays = scale::rayMap(r.cam);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0, 1.0f);
  for (std::size_t k = 0; k < centres.size(); ++k) {
    const Vector3d dir = Eigen::AngleAxisd(tilts[k] * M_PI / 180, Vector3d::UnitY()) * Vector3d::UnitZ();
    const Vector3d target(centres[k], 0, 0);
    View v{geom::lookAt(target + 400 * dir, -dir, Vector3d(0, 1, 0)), {}};
    // The wall's depth per pixel (its ray meets z = 0), with 1 mm of noise.
    v.depth.assign(r.rays.size(), 0);
    const Vector3d c = v.pose.center();
    for (std::size_t i = 0; i < r.rays.size(); ++i) {
      if (!std::isfinite(r.rays[i].x)) continue;
      const Vector3d d = v.pose.R.transpose() * Vector3d(r.rays[i].x, r.rays[i].y, 1);
      const double t = -c.z() / d.z();
      if (t > 0) v.depth[i] = static_cast<float>(t) + noise(rng);
    }
    r.views.push_back(std::move(v));
  }
  return r;
}

// The polylines' projections into one view, drawn `px` wide where `keep` says (all when empty), and `thin` ones
// 3 px wide.
cv::Mat region(const Rig& r, const View& v, const std::vector<Polyline>& lines, int px = 9,
               const std::function<bool(const Vector3d&)>& keep = {}, const std::vector<Polyline>& thin = {}) {
  cv::Mat m = cv::Mat::zeros(r.cam.height, r.cam.width, CV_8U);
  auto draw = [&](const Polyline& line, int w) {
    for (std::size_t i = 1; i < line.size(); ++i) {
      if (keep && !keep(line[i])) continue;
      const auto a = r.cam.project(v.pose.apply(line[i - 1])), b = r.cam.project(v.pose.apply(line[i]));
      if (a && b) cv::line(m, cv::Point(cvRound(a->x()), cvRound(a->y())), cv::Point(cvRound(b->x()), cvRound(b->y())), 255, w);
    }
  };
  for (const auto& line : lines) draw(line, px);
  for (const auto& line : thin) draw(line, 3);
  return m;
}

// The crack's points as the vote leaves them: every 3 mm along the part of it between x0 and x1.
std::vector<Eigen::Vector3f> pointsOn(const Polyline& p, double x0, double x1) {
  std::vector<Eigen::Vector3f> out;
  for (std::size_t i = 0; i < p.size(); i += 3)
    if (p[i].x() >= x0 && p[i].x() <= x1) out.push_back(p[i].cast<float>());
  return out;
}

quantify::TracePlane planeOf(const std::vector<Eigen::Vector3f>& pts, const Rig& r) {
  cluster::Instance inst;
  for (std::uint32_t i = 0; i < pts.size(); ++i) inst.points.push_back(i);
  cluster::describe(inst, pts);
  Vector3d toward = Vector3d::Zero();
  for (const auto& v : r.views) toward += (v.pose.center() - inst.centroid).normalized();
  return quantify::tracePlane(inst.centroid, inst.axes, inst.extent, toward);
}

// The share of the crack's samples a view sees.
double seen(const Rig& r, const View& v, const Polyline& p) {
  int in = 0;
  for (const auto& q : p)
    if (const auto px = r.cam.project(v.pose.apply(q)); px && r.cam.inside(*px)) ++in;
  return static_cast<double>(in) / p.size();
}

// The part of `p` some view holds in its image.
Polyline seenPart(const Rig& r, const Polyline& p) {
  Polyline out;
  for (const auto& q : p)
    if (std::any_of(r.views.begin(), r.views.end(), [&](const View& v) {
          const auto px = r.cam.project(v.pose.apply(q));
          return px && r.cam.inside(*px);
        }))
      out.push_back(q);
  return out;
}

// A trace on the plane of `own`, each view's region the lines drawn `px` wide where `keep` says.
quantify::CrackTrace layOut(const Rig& r, const std::vector<Polyline>& lines,
                            const std::function<bool(const Vector3d&)>& keep, const std::vector<Eigen::Vector3f>& own,
                            int px = 9, const std::vector<Polyline>& thin = {}) {
  quantify::CrackTrace t(planeOf(own, r), 0.5);
  for (std::size_t k = 0; k < r.views.size(); ++k)
    t.addView(static_cast<int>(k), region(r, r.views[k], lines, px, keep, thin), r.views[k].depth, r.rays, r.cam, r.views[k].pose);
  return t;
}

// A 200 mm branch leaving the crack at its sample 350 (x = 0), `deg` degrees off its direction there.
Polyline branchOf(const Polyline& crack, double deg = 35) {
  Polyline branch;
  const Vector3d at = crack[350];
  const double heading = std::atan2(crack[355].y() - crack[345].y(), crack[355].x() - crack[345].x()) + deg * M_PI / 180;
  for (double s = 0; s <= 200; s += 1) branch.push_back(at + s * Vector3d(std::cos(heading), std::sin(heading), 0));
  return branch;
}

// An ellipse with semi-axes a, b about the origin on the wall, as 720 points of its outline.
Polyline ellipse(double a, double b) {
  Polyline outline;
  for (int k = 0; k < 720; ++k) outline.emplace_back(a * std::cos(k * M_PI / 360), b * std::sin(k * M_PI / 360), 0);
  return outline;
}

// The outline's projection into one view, filled: an area defect's region there.
cv::Mat filledRegion(const Rig& r, const View& v, const Polyline& outline) {
  cv::Mat m = cv::Mat::zeros(r.cam.height, r.cam.width, CV_8U);
  std::vector<cv::Point> px;
  for (const auto& q : outline)
    if (const auto p = r.cam.project(v.pose.apply(q))) px.emplace_back(cvRound(p->x()), cvRound(p->y()));
  cv::fillPoly(m, std::vector<std::vector<cv::Point>>{px}, 255);
  return m;
}

// The points the vote keeps of an area defect: a grid over the middle of it.
std::vector<Eigen::Vector3f> middlePoints() {
  std::vector<Eigen::Vector3f> pts;
  for (double x = -120; x <= 120; x += 6)
    for (double y = -60; y <= 60; y += 6) pts.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
  return pts;
}

}  // namespace

TEST_CASE("a crack no view holds whole is traced whole from its pieces, at its length on the wall") {
  const Polyline crack = crackLine();
  const double truth = lengthOf(crack);
  const Rig r = rig({-260, -90, 90, 260}, {0, 15, -15, 5});
  for (const auto& v : r.views) REQUIRE(seen(r, v, crack) < 0.75);
  const auto own = pointsOn(crack, -180, 180);  // the vote kept its middle half
  quantify::CrackTrace trace(planeOf(own, r), 0.5);
  for (std::size_t k = 0; k < r.views.size(); ++k)
    trace.addView(static_cast<int>(k), region(r, r.views[k], {crack}), r.views[k].depth, r.rays, r.cam, r.views[k].pose);
  const auto t = trace.measure(0.5, own);
  INFO("length " << t.length << " truth " << truth << " pieces " << t.pieces);
  CHECK(t.pieces == 1);
  CHECK(std::abs(t.length - truth) < 0.02 * truth);
  CHECK(t.widthMm > 3);  // the masks' agreed width (9 px at 0.5 mm), not the crack's
  CHECK(t.widthMm < 7);
  CHECK(t.ends.size() == 2);
  // Views without depth (a dataset of photos) lay every pixel on the plane: the same length on a flat wall.
  quantify::CrackTrace flat(planeOf(own, r), 0.5);
  for (std::size_t k = 0; k < r.views.size(); ++k)
    flat.addView(static_cast<int>(k), region(r, r.views[k], {crack}), {}, r.rays, r.cam, r.views[k].pose);
  CHECK(std::abs(flat.measure(0.5, own).length - truth) < 0.02 * truth);
}

TEST_CASE("what one view's mask adds alone is voted out by the views that see it without") {
  const Polyline crack = crackLine();
  const double truth = lengthOf(crack);
  const Rig r = rig({-60, 0, 60}, {-10, 0, 10});
  // View 1's mask also holds an 80 mm stroke leaving the crack at x = 0 (a joint, a shadow read as crack).
  Polyline stroke;
  for (double s = 0; s <= 80; s += 1) stroke.emplace_back(s * std::cos(1.0), crack[350].y() + s * std::sin(1.0), 0);
  const auto own = pointsOn(crack, -200, 200);
  quantify::CrackTrace trace(planeOf(own, r), 0.5);
  for (std::size_t k = 0; k < r.views.size(); ++k) {
    std::vector<Polyline> lines{crack};
    if (k == 1) lines.push_back(stroke);
    trace.addView(static_cast<int>(k), region(r, r.views[k], lines), r.views[k].depth, r.rays, r.cam, r.views[k].pose);
  }
  const auto t = trace.measure(0.5, own);
  // These views see x within about +-300 mm: the crack there, not the stroke.
  Polyline seenPart;
  for (const auto& q : crack)
    for (const auto& v : r.views)
      if (const auto px = r.cam.project(v.pose.apply(q)); px && r.cam.inside(*px)) {
        seenPart.push_back(q);
        break;
      }
  const double inView = lengthOf(seenPart);
  INFO("length " << t.length << " crack in view " << inView << " (whole " << truth << ")");
  CHECK(t.length < inView + 20);  // with the stroke it would be 80 mm longer
  CHECK(t.length > inView - 30);
}

TEST_CASE("a crossing crack no instance claims stays out of the crack's length") {
  // A T: the crack ends on a bar at x = 350 that runs 300 mm up and down; both are in every mask.
  const Polyline crack = crackLine(-350, 350);
  Polyline bar;
  for (double y = -150; y <= 150; y += 1) bar.emplace_back(350 + 0.05 * y, crack.back().y() + y, 0);
  const Rig r = rig({-250, -80, 90, 260, 330}, {0, 10, -10, 0, 20});
  const auto own = pointsOn(crack, -200, 250);
  quantify::CrackTrace trace(planeOf(own, r), 0.5);
  for (std::size_t k = 0; k < r.views.size(); ++k)
    trace.addView(static_cast<int>(k), region(r, r.views[k], {crack, bar}), r.views[k].depth, r.rays, r.cam, r.views[k].pose);
  const auto t = trace.measure(0.5, own);
  const double truth = lengthOf(crack);
  INFO("length " << t.length << " crack " << truth << " bar " << lengthOf(bar));
  CHECK(std::abs(t.length - truth) < 0.03 * truth);
  // Given no points, every chain is measured: the crack and the bar.
  const auto all = trace.measure(0.5);
  CHECK(all.length > truth + 0.8 * lengthOf(bar));
}

TEST_CASE("a view that holds the crack only where another crosses it does not vote against the rest") {
  // The crack is masked by four views that each hold a stretch of it. Three more views see its left half but
  // detected only crack B, which crosses it at x = -150: their part of this crack is the piece of B's mask nearer
  // this crack's line than B's (as quantify::wholeRegions hands it), a patch about as long as it is wide.
  const Polyline crack = crackLine();
  const double truth = lengthOf(crack);
  Polyline b;
  for (double y = -120; y <= 120; y += 1) b.emplace_back(-150 + 0.1 * y, crack[200].y() + y, 0);
  const Rig r = rig({-260, -90, 90, 260, -250, -230, -210}, {0, 15, -15, 5, 0, 10, -10});
  auto distance = [](const Polyline& line, const Vector3d& q) {
    double best = 1e30;
    for (const auto& p : line) best = std::min(best, (p - q).norm());
    return best;
  };
  // B's mask in view k, kept where a pixel's point on the wall is nearer this crack than B.
  auto crossing = [&](std::size_t k) {
    cv::Mat m = region(r, r.views[k], {b});
    const geom::Pose& pose = r.views[k].pose;
    for (int y = 0; y < m.rows; ++y)
      for (int x = 0; x < m.cols; ++x) {
        if (!m.at<uchar>(y, x)) continue;
        const auto ray = r.rays[static_cast<std::size_t>(y) * r.cam.width + x];
        const Vector3d d = pose.R.transpose() * Vector3d(ray.x, ray.y, 1), c = pose.center();
        const Vector3d q = c - c.z() / d.z() * d;
        if (distance(crack, q) >= distance(b, q)) m.at<uchar>(y, x) = 0;
      }
    return m;
  };
  const auto own = pointsOn(crack, -180, 180);
  auto traceWith = [&](const std::function<cv::Mat(std::size_t)>& late) {
    quantify::CrackTrace t(planeOf(own, r), 0.5);
    for (std::size_t k = 0; k < r.views.size(); ++k)
      t.addView(static_cast<int>(k), k < 4 ? region(r, r.views[k], {crack}) : late(k), r.views[k].depth, r.rays, r.cam,
                r.views[k].pose);
    return t.measure(0.5, own);
  };
  for (std::size_t k = 4; k < r.views.size(); ++k) REQUIRE(cv::countNonZero(crossing(k)) > 50);
  const auto t = traceWith(crossing);
  INFO("with the crossing's patches: " << t.length << " truth " << truth);
  CHECK(std::abs(t.length - truth) < 0.02 * truth);  // 200 mm short if their silence on the left end counted
  // Views that hold a stretch of this crack (x -170..-130) and not its left end vote that end out.
  const auto s = traceWith([&](std::size_t k) {
    return region(r, r.views[k], {crack}, 9, [](const Vector3d& p) { return p.x() > -170 && p.x() < -130; });
  });
  INFO("with stretches: " << s.length);
  CHECK(s.length < truth - 100);
}

TEST_CASE("a crack split in two joins; a crack and its branch do not") {
  const Polyline crack = crackLine();
  const double truth = lengthOf(crack);
  const Rig r = rig({-260, -90, 90, 260}, {0, 15, -15, 5});
  auto traceOf = [&](const std::vector<Polyline>& lines, const std::function<bool(const Vector3d&)>& keep,
                     const std::vector<Eigen::Vector3f>& own) { return layOut(r, lines, keep, own).measure(0.5, own); };
  // Two instances, their points 100 mm apart, their masks split where ownership splits them (x = 0).
  const auto left = traceOf({crack}, [](const Vector3d& p) { return p.x() < 0; }, pointsOn(crack, -330, -50));
  const auto right = traceOf({crack}, [](const Vector3d& p) { return p.x() >= 0; }, pointsOn(crack, 50, 330));
  CHECK(quantify::tracesJoin(left, right));
  const auto joined = quantify::joinTraces({&left, &right});
  INFO("left " << left.length << " right " << right.length << " joined " << joined.length << " truth " << truth);
  CHECK(std::abs(joined.length - truth) < 0.02 * truth);
  CHECK(joined.ends.size() == 2);
  CHECK(joined.endToEnd > 0.95 * (crack.back() - crack.front()).norm());
  // A branch leaves the crack at x = 0, 35 degrees off its direction there; the clustering cut the crack 10 mm
  // before the junction, so the right instance holds the right half, the branch and those 10 mm. Measured as one
  // network, the crack runs straight through the junction and the branch ends there: the left instance is measured
  // for the whole crack, the right for the branch, and the two do not join.
  const Polyline branch = branchOf(crack);
  auto withBranch = pointsOn(crack, -8, 330);
  for (std::size_t i = 20; i < branch.size(); i += 3) withBranch.push_back(branch[i].cast<float>());
  const auto leftPoints = pointsOn(crack, -330, -60);
  const auto rightAndBranch = layOut(r, {crack, branch}, [](const Vector3d& p) { return p.x() >= -10; }, withBranch);
  const auto leftOfCut = layOut(r, {crack}, [](const Vector3d& p) { return p.x() < -10; }, leftPoints);
  const auto net = quantify::measureNetwork({{&leftOfCut, &leftPoints}, {&rightAndBranch, &withBranch}});
  const Polyline branchSeen = seenPart(r, branch);  // the views are 270 mm tall: the branch leaves them 150 mm from the crack
  INFO("crack " << net.lengths[0].length << " (truth " << truth << "), branch " << net.lengths[1].length << " (in view "
                << lengthOf(branchSeen) << ")");
  CHECK(std::abs(net.lengths[0].length - truth) < 0.02 * truth);
  CHECK(std::abs(net.lengths[1].length - lengthOf(branchSeen)) < 0.05 * lengthOf(branchSeen));
  CHECK(net.partOf == std::vector<int>{-1, -1});
  CHECK_FALSE(quantify::tracesJoin(net.lengths[0], net.lengths[1]));
  // The right instance's points along the crack are the crack's, not the branch's: they join the left instance
  // (measured for the crack already, so they add no length).
  REQUIRE(net.splits.size() == 1);
  CHECK(net.splits[0].member == 1);
  CHECK(net.splits[0].joins == 0);
  CHECK(net.splits[0].length.length == 0);
  const std::size_t rightOnCrack = pointsOn(crack, -8, 330).size();
  std::size_t ofCrack = 0;
  for (std::size_t i : net.splits[0].points) ofCrack += i < rightOnCrack;
  INFO(net.splits[0].points.size() << " points join the crack, " << ofCrack << " of the " << rightOnCrack << " the right instance has on it");
  CHECK(ofCrack > 0.95 * net.splits[0].points.size());
  CHECK(ofCrack > 0.8 * rightOnCrack);
  // One instance whose points lie along both (the clustering kept the branch with its crack): measured for the
  // crack through the junction, the branch split off with the points along it.
  auto both = pointsOn(crack, -330, 330);
  const std::size_t onCrack = both.size();
  both.insert(both.end(), withBranch.begin() + static_cast<std::ptrdiff_t>(withBranch.size() - (branch.size() - 20 + 2) / 3), withBranch.end());
  const auto whole = layOut(r, {crack, branch}, {}, both);
  const auto kept = quantify::measureNetwork({{&whole, &both}});
  INFO("kept " << kept.lengths[0].length << " splits " << kept.splits.size());
  CHECK(std::abs(kept.lengths[0].length - truth) < 0.02 * truth);
  REQUIRE(kept.splits.size() == 1);
  CHECK(std::abs(kept.splits[0].length.length - lengthOf(branchSeen)) < 0.05 * lengthOf(branchSeen));
  std::size_t ofBranch = 0;
  for (std::size_t i : kept.splits[0].points) ofBranch += i >= onCrack;
  CHECK(ofBranch > 0.8 * kept.splits[0].points.size());
  CHECK(ofBranch > 0.5 * (both.size() - onCrack));
  // The same cut with no branch joins.
  const auto rightOfCut = traceOf({crack}, [](const Vector3d& p) { return p.x() >= -10; }, pointsOn(crack, -8, 330));
  CHECK(quantify::tracesJoin(leftOfCut.measure(0.5, leftPoints), rightOfCut));
  // Two cracks in line 150 mm apart are two cracks.
  const auto farRight = traceOf({crack}, [](const Vector3d& p) { return p.x() >= 150; }, pointsOn(crack, 200, 330));
  const auto farLeft = traceOf({crack}, [](const Vector3d& p) { return p.x() < 0; }, pointsOn(crack, -330, -50));
  CHECK_FALSE(quantify::tracesJoin(farLeft, farRight));
}

TEST_CASE("a branch leaving its crack at a shallow angle is measured from the junction, not from where the masks part") {
  // The masks 15 px (7.5 mm) wide, the branch 20-30 degrees off the crack: the two masks run as one band for
  // 15-25 mm before they part, and the band's skeleton forks there. One instance holds the crack left of the
  // junction and the branch (the clustering keeps a branch this close to its crack's direction with it), the other
  // the crack's right half: the crack is measured through the junction, the branch from it. Then every view's mask
  // also holds a speck bridging the two a little after they parted (a segmentation model's ragged outline), where
  // their centre lines are 13, 16 or 19 mm apart: the band holds a hole there. At 13 mm it is a pinhole, filled (left,
  // the 20-degree crack came out 3 % long); at 16 mm a sliver that, filled, would make the two one band past the
  // junction (the 20-degree branch was paired with the crack's far half), so it stays.
  const Polyline crack = crackLine();
  const double truth = lengthOf(crack);
  const Rig r = rig({-260, -90, 90, 260}, {0, 15, -15, 5});
  for (const double speckMm : {0.0, 13.0, 16.0, 19.0})
    for (const double deg : {20.0, 25.0, 30.0}) {
      const Polyline branch = branchOf(crack, deg);
      const Polyline branchSeen = seenPart(r, branch);
      std::vector<Polyline> thin;
      if (speckMm > 0) {
        const double s = speckMm / std::sin(deg * M_PI / 180);
        const Vector3d onBranch = branch[static_cast<std::size_t>(s)];
        thin.push_back({Vector3d(onBranch.x(), crackY(onBranch.x()), 0), onBranch});
      }
      auto leftAndBranch = pointsOn(crack, -330, -12);
      for (std::size_t i = 12; i < branch.size(); i += 3) leftAndBranch.push_back(branch[i].cast<float>());
      const auto rightPoints = pointsOn(crack, 12, 330);
      const auto leftTrace = layOut(r, {crack, branch}, [&](const Vector3d& p) { return p.x() < 0 || p.y() > crackY(p.x()) + 1; },
                                    leftAndBranch, 15, thin);
      const auto rightTrace = layOut(r, {crack}, [](const Vector3d& p) { return p.x() >= 0; }, rightPoints, 15);
      const auto net = quantify::measureNetwork({{&leftTrace, &leftAndBranch}, {&rightTrace, &rightPoints}});
      double crackLength = 0, branchLength = 0;
      for (const auto& l : net.lengths) crackLength = std::max(crackLength, l.length);
      for (const auto& sp : net.splits) branchLength = std::max(branchLength, sp.length.length);
      for (const auto& l : net.lengths)
        if (l.length < crackLength) branchLength = std::max(branchLength, l.length);
      INFO("speck at " << speckMm << " mm, " << deg << " degrees: crack " << crackLength << " (truth " << truth << "), branch "
                                           << branchLength << " (in view " << lengthOf(branchSeen) << ")");
      CHECK(std::abs(crackLength - truth) < 0.02 * truth);
      CHECK(std::abs(branchLength - lengthOf(branchSeen)) < 0.03 * lengthOf(branchSeen));
    }
}

TEST_CASE("a crack's piece beyond a gap in its band joins the crack; a piece beside it does not") {
  // The crack and a branch at x = 0 (as above), two instances cut at x = -10. No view's mask has the crack
  // between x = 200 and 220, and the vote kept no points beyond x = 180: the last 130 mm is a piece of the band
  // that no instance's points lie along, facing the crack's end across a 20 mm gap. A second line 40 mm beside
  // the crack (x 60..160), in every mask and with no points, is a piece too, but beside the crack, not facing it.
  const Polyline crack = crackLine();
  const double truth = lengthOf(crack);
  const Rig r = rig({-260, -90, 90, 260}, {0, 15, -15, 5});
  const Polyline branch = branchOf(crack);
  Polyline beside;
  for (double x = 60; x <= 160; x += 1) beside.emplace_back(x, crack[350 + static_cast<int>(x)].y() - 40, 0);
  auto gap = [](const Vector3d& p) { return p.x() >= 200 && p.x() <= 220; };
  auto rightPoints = pointsOn(crack, -8, 180);
  for (std::size_t i = 20; i < branch.size(); i += 3) rightPoints.push_back(branch[i].cast<float>());
  const auto leftPoints = pointsOn(crack, -330, -60);
  const auto right = layOut(r, {crack, branch}, [&](const Vector3d& p) { return p.x() >= -10 && !gap(p); }, rightPoints);
  const auto left = layOut(r, {crack}, [](const Vector3d& p) { return p.x() < -10; }, leftPoints);
  const auto net = quantify::measureNetwork({{&left, &leftPoints}, {&right, &rightPoints}});
  INFO("crack " << net.lengths[0].length << " (truth " << truth << "), branch " << net.lengths[1].length);
  CHECK(std::abs(net.lengths[0].length - truth) < 0.02 * truth);  // 20 mm gap and all; without the piece 580 mm
  CHECK(net.lengths[1].length < 160);                                  // the branch in view, not the piece
  // A lone trace with the same gap (one instance, its points short of the gap) is measured whole too.
  auto lonePoints = pointsOn(crack, -330, 180);
  const auto lone = layOut(r, {crack}, [&](const Vector3d& p) { return !gap(p); }, lonePoints).measure(0.5, lonePoints);
  INFO("lone trace " << lone.length);
  CHECK(std::abs(lone.length - truth) < 0.02 * truth);
  // The line beside the crack stays out of both.
  const auto rightBeside = layOut(r, {crack, branch, beside}, [&](const Vector3d& p) { return p.x() >= -10 && !gap(p); },
                                  rightPoints);
  const auto withBeside = quantify::measureNetwork({{&left, &leftPoints}, {&rightBeside, &rightPoints}});
  INFO("with the line beside: crack " << withBeside.lengths[0].length << ", branch " << withBeside.lengths[1].length);
  CHECK(std::abs(withBeside.lengths[0].length - net.lengths[0].length) < 5);
  CHECK(std::abs(withBeside.lengths[1].length - net.lengths[1].length) < 5);
  // So does a line leaving sideways 30 mm from the crack's left end (an L's arm, 80 mm, no points).
  Polyline sideways;
  for (double y = 30; y <= 110; y += 1) sideways.emplace_back(crack.front().x(), crack.front().y() + y, 0);
  const auto leftL = layOut(r, {crack, sideways}, [](const Vector3d& p) { return p.x() < -10; }, leftPoints);
  const auto withL = quantify::measureNetwork({{&leftL, &leftPoints}, {&right, &rightPoints}});
  INFO("with the L: crack " << withL.lengths[0].length);
  CHECK(std::abs(withL.lengths[0].length - net.lengths[0].length) < 5);
}

TEST_CASE("a crack that runs out of every view has an open end: its length is a lower bound") {
  // The crack runs from x = -350 to 700 mm; the views see x up to about 500. Its left end is seen, with wall
  // beyond it; its right end is where the last view's image stops.
  const Polyline crack = crackLine(-350, 700);
  const Rig r = rig({-260, -90, 90, 260}, {0, 15, -15, 5});
  const auto own = pointsOn(crack, -180, 180);
  const auto t = layOut(r, {crack}, {}, own).measure(0.5, own);
  REQUIRE(t.ends.size() == 2);
  for (const auto& e : t.ends) {
    INFO("end at x = " << e.at.x() << (e.inSight ? ": seen past" : ": open"));
    CHECK(e.inSight == (e.at.x() < 0));
  }
  // The same crack from -350 to 350, inside the views: both ends seen.
  const Polyline inside = crackLine();
  const auto whole = layOut(r, {inside}, {}, own).measure(0.5, own);
  REQUIRE(whole.ends.size() == 2);
  CHECK(whole.ends[0].inSight);
  CHECK(whole.ends[1].inSight);
}

TEST_CASE("a crack whose views' masks go on past its end as another defect has an open end there") {
  // The crack's masks stop at x = 150 in every view; its left end is at x = -350. Beyond 150 the views hold either
  // bare wall, or a band of another class along the rest of the crack (a detector that called it a lifting there):
  // then no view saw the crack stop at 150.
  const Polyline crack = crackLine();
  const Rig r = rig({-260, -90, 90, 260}, {0, 15, -15, 5});
  const auto own = pointsOn(crack, -180, 100);
  auto lay = [&](bool beyondAsOther) {
    quantify::CrackTrace t(planeOf(own, r), 0.5);
    for (std::size_t k = 0; k < r.views.size(); ++k) {
      const cv::Mat mine = region(r, r.views[k], {crack}, 9, [](const Vector3d& q) { return q.x() < 150; });
      cv::Mat classes = cv::Mat::zeros(mine.size(), CV_16U);
      if (beyondAsOther)
        classes.setTo(1 << 7, region(r, r.views[k], {crack}, 15, [](const Vector3d& q) { return q.x() >= 150; }));
      classes.setTo(1, mine);
      t.addView(static_cast<int>(k), mine, r.views[k].depth, r.rays, r.cam, r.views[k].pose,
                quantify::CrackTrace::defectBlocks(classes, r.cam));
    }
    return t.measure(0.5, own);
  };
  for (bool other : {false, true}) {
    const auto t = lay(other);
    REQUIRE(t.ends.size() == 2);
    for (const auto& e : t.ends) {
      INFO((other ? "another class beyond 150: " : "bare wall beyond 150: ") << "end at x = " << e.at.x()
                                                                             << (e.inSight ? ": seen past" : ": open"));
      CHECK(e.inSight == (!other || e.at.x() < 0));
    }
  }
}

TEST_CASE("an area defect no view holds whole is covered whole by the views' regions on the wall") {
  // An elliptical spalling 600 x 190 mm (area pi a b) on the wall, each view's region its projection filled, as
  // run/area_traces lays the masks of the views that detected a defect larger than any one of them holds.
  const double a = 300, b = 95, truth = M_PI * a * b;
  const Polyline outline = ellipse(a, b);
  const Rig r = rig({-260, -90, 90, 260}, {0, 15, -15, 5});
  for (const auto& q : outline) {  // the views together see all of it
    bool any = false;
    for (const auto& v : r.views)
      if (const auto p = r.cam.project(v.pose.apply(q)); p && r.cam.inside(*p)) any = true;
    REQUIRE(any);
  }
  const auto pts = middlePoints();
  const double cell = 2;
  quantify::CrackTrace trace(planeOf(pts, r), cell, false);
  for (std::size_t k = 0; k < r.views.size(); ++k) {
    const cv::Mat m = filledRegion(r, r.views[k], outline);
    quantify::CrackTrace one(planeOf(pts, r), cell, false);
    one.addView(0, m, r.views[k].depth, r.rays, r.cam, r.views[k].pose);
    CHECK(one.keptCells(0.5).size() * cell * cell < 0.8 * truth);  // no view holds it whole
    CHECK(one.unseenOutline(0.5) > 0.1);  // and alone it stops at the view's border
    trace.addView(static_cast<int>(k), m, r.views[k].depth, r.rays, r.cam, r.views[k].pose);
  }
  const double cells = trace.keptCells(0.5).size() * cell * cell, area = trace.keptArea(0.5);
  INFO("area " << area << " (cells " << cells << ") truth " << truth << ", outline unseen " << trace.unseenOutline(0.5));
  CHECK(cells > truth);  // the cells' edge lies outside the outline
  CHECK(std::abs(area - truth) < 0.005 * truth);
  CHECK(trace.unseenOutline(0.5) == 0);  // every part of the outline is inside some view, clear of its border
}

TEST_CASE("an area defect that runs out of every view has an outline no view saw past: its area a lower bound") {
  // The same views; an ellipse 1400 x 190 mm runs beyond the first and the last view's border at both ends.
  const double a = 700, b = 95;
  const Polyline outline = ellipse(a, b);
  const Rig r = rig({-260, -90, 90, 260}, {0, 15, -15, 5});
  quantify::CrackTrace trace(planeOf(middlePoints(), r), 2, false);
  for (std::size_t k = 0; k < r.views.size(); ++k)
    trace.addView(static_cast<int>(k), filledRegion(r, r.views[k], outline), r.views[k].depth, r.rays, r.cam, r.views[k].pose);
  const double unseen = trace.unseenOutline(0.5);
  INFO("outline unseen " << unseen << ", area " << trace.keptArea(0.5) << " of " << M_PI * a * b);
  CHECK(trace.keptArea(0.5) < 0.9 * M_PI * a * b);
  CHECK(unseen > 0.05);
  CHECK(unseen < 0.5);  // its long sides are seen
}
