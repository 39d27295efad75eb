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
// The components of the class's mask that at least `minShare` of the projected points' hits fall in, within
// `nearPx` of a projected point (a few point spacings, so the instance's own part of a shared region).
Region regionOf(const InstancePoints& instance, const geom::Camera& camera, const geom::Pose& pose, const cv::Mat& mask,
                double minShare = 0.05, int nearPx = 8);

}  // namespace dm::quantify
