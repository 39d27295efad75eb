// Which images to measure a defect in (paper 000 §2.6: the representative image is the one that observes most
// of its points), and the mask region there: the connected region(s) of the defect's class that its projected
// points hit.
#pragma once
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"

namespace dm::quantify {

struct InstancePoints {
  int cls = 0;
  std::vector<Eigen::Vector3f> points;  // world (mm)
};

struct ViewHits {
  int frame = 0;
  int hits = 0;           // points that project onto a mask pixel of the instance's class
  double distanceMm = 0;  // mean camera distance of those points
};

// Per instance, adds this frame's hits (when any) to `hits[instance]`. `mask`: CV_16U class bitmasks at the
// camera's size.
void addViewHits(const std::vector<InstancePoints>& instances, const geom::Camera& camera, const geom::Pose& pose,
                 const cv::Mat& mask, int frame, std::vector<std::vector<ViewHits>>& hits);

// The k best views: most hits first, then the nearer, then the lower frame index.
std::vector<ViewHits> bestViews(std::vector<ViewHits> hits, int k);

struct Region {
  cv::Mat mask;             // CV_8U, 255 inside, the view's size
  cv::Rect box;             // bounding box
  int pixels = 0, components = 0, hits = 0;
};
// Which instance each pixel belongs to, for instances sharing a view: the one with the nearest projected point
// (CV_32S, instance index, -1 where none of them projects). One mask region can hold two instances (crossing
// cracks split by direction, a detection spanning two defects); each gets the part nearer its own points.
cv::Mat ownership(const std::vector<const InstancePoints*>& instances, const geom::Camera& camera, const geom::Pose& pose);

// The connected components (8-connected, CV_32S labels, 0 outside) of one class's pixels in a class-bitmask raster:
// computed once per view and class, shared by every defect of the class measured there.
cv::Mat classComponents(const cv::Mat& mask, int cls);

// Per instance, the component of the class's mask (`components`: classComponents of the instances' class) that
// holds the most of its projected points, when that is at least `minShare` of all its points (the view detected it
// whole enough to say which region it is); 0 otherwise.
std::vector<int> mainComponents(const std::vector<const InstancePoints*>& instances, const geom::Camera& camera,
                                const geom::Pose& pose, const cv::Mat& mask, const cv::Mat& components,
                                double minShare = 0.5);

// The components of the class's mask that at least `minShare` of the projected points' hits fall in; with an
// ownership map, only the pixels `owner` owns; with `nearPx` > 0, only those within nearPx of a projected point
// (for cracks, whose points follow them closely: a crossing partner measured from another view is cut off).
// `components`: classComponents(mask, instance.cls), computed here when empty.
Region regionOf(const InstancePoints& instance, const geom::Camera& camera, const geom::Pose& pose, const cv::Mat& mask,
                double minShare = 0.05, const cv::Mat* owners = nullptr, int owner = -1, int nearPx = 0,
                const cv::Mat& components = cv::Mat());

// Several instances' regions in one view, whole (every pixel of the components each hits, not only near its
// points): the components of the class's mask that at least `minShare` of an instance's hits fall in; a
// component two or more instances hit is split between those (and only those) by the nearest projected point, so
// the part of a mask beyond an instance's points stays with it however near another crack's points are.
// `components`: classComponents(mask, cls) of the instances' class.
std::vector<Region> wholeRegions(const std::vector<const InstancePoints*>& instances, const geom::Camera& camera,
                                 const geom::Pose& pose, const cv::Mat& mask, const cv::Mat& components, double minShare = 0.05);

}  // namespace dm::quantify
