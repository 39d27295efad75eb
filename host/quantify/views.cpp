#include "views.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

namespace dm::quantify {

namespace {

template <class F>
void forEachHit(const InstancePoints& inst, const geom::Camera& cam, const geom::Pose& pose, const cv::Mat& mask, F&& f) {
  const std::uint16_t bit = static_cast<std::uint16_t>(1u << inst.cls);
  for (const auto& p : inst.points) {
    const Eigen::Vector3d pc = pose.apply(p.cast<double>());
    if (pc.z() <= 0) continue;
    const auto px = cam.project(pc);
    if (!px || !cam.inside(*px)) continue;
    const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
    if (u < 0 || v < 0 || u >= mask.cols || v >= mask.rows) continue;
    if (mask.at<std::uint16_t>(v, u) & bit) f(u, v, pc.norm());
  }
}

}  // namespace

void addViewHits(const std::vector<InstancePoints>& instances, const geom::Camera& camera, const geom::Pose& pose,
                 const cv::Mat& mask, int frame, std::vector<std::vector<ViewHits>>& hits) {
  CV_Assert(mask.type() == CV_16UC1 && mask.cols == camera.width && mask.rows == camera.height);
  hits.resize(instances.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (std::size_t i = 0; i < instances.size(); ++i) {
    ViewHits h{frame, 0, 0};
    forEachHit(instances[i], camera, pose, mask, [&](int, int, double dist) {
      ++h.hits;
      h.distanceMm += dist;
    });
    if (h.hits > 0) {
      h.distanceMm /= h.hits;
      hits[i].push_back(h);
    }
  }
}

std::vector<ViewHits> bestViews(std::vector<ViewHits> hits, int k) {
  std::sort(hits.begin(), hits.end(), [](const ViewHits& a, const ViewHits& b) {
    if (a.hits != b.hits) return a.hits > b.hits;
    if (a.distanceMm != b.distanceMm) return a.distanceMm < b.distanceMm;
    return a.frame < b.frame;
  });
  if (static_cast<int>(hits.size()) > k) hits.resize(k);
  return hits;
}

Region regionOf(const InstancePoints& inst, const geom::Camera& camera, const geom::Pose& pose, const cv::Mat& mask,
                double minShare, int nearPx) {
  const std::uint16_t bit = static_cast<std::uint16_t>(1u << inst.cls);
  cv::Mat classMask(mask.size(), CV_8U);
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x) classMask.at<uchar>(y, x) = (mask.at<std::uint16_t>(y, x) & bit) ? 255 : 0;
  cv::Mat labels;
  cv::connectedComponents(classMask, labels, 8, CV_32S);
  std::map<int, int> count;
  int total = 0;
  cv::Mat near = cv::Mat::zeros(mask.size(), CV_8U);
  forEachHit(inst, camera, pose, mask, [&](int u, int v, double) {
    ++count[labels.at<int>(v, u)];
    ++total;
    cv::circle(near, {u, v}, nearPx, 255, cv::FILLED);
  });
  Region r;
  r.mask = cv::Mat::zeros(mask.size(), CV_8U);
  r.hits = total;
  for (const auto& [label, c] : count) {
    if (label == 0 || c < std::max(1.0, minShare * total)) continue;
    r.mask.setTo(255, labels == label);
    ++r.components;
  }
  // Only the part of those components near the instance's points: one mask region can hold two instances
  // (crossing cracks split by direction, a detection spanning two defects).
  cv::bitwise_and(r.mask, near, r.mask);
  r.pixels = cv::countNonZero(r.mask);
  if (r.pixels > 0) r.box = cv::boundingRect(r.mask);
  return r;
}

}  // namespace dm::quantify
