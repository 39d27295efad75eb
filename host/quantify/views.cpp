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

// Where an instance's projected points land on its class's mask, and the components (`labels`) at least
// `minShare` of those hits fall in (sorted).
struct ComponentHits {
  std::vector<cv::Point> pixels;
  std::vector<int> chosen;
};
ComponentHits componentHits(const InstancePoints& inst, const geom::Camera& camera, const geom::Pose& pose,
                            const cv::Mat& mask, const cv::Mat& labels, double minShare) {
  ComponentHits h;
  std::map<int, int> count;
  forEachHit(inst, camera, pose, mask, [&](int u, int v, double) {
    h.pixels.emplace_back(u, v);
    ++count[labels.at<int>(v, u)];
  });
  const double total = static_cast<double>(h.pixels.size());
  for (const auto& [label, c] : count)
    if (label != 0 && c >= std::max(1.0, minShare * total)) h.chosen.push_back(label);
  return h;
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

cv::Mat ownership(const std::vector<const InstancePoints*>& instances, const geom::Camera& camera, const geom::Pose& pose) {
  cv::Mat seeds(camera.height, camera.width, CV_8U, cv::Scalar(255));
  cv::Mat seedOwner(camera.height, camera.width, CV_32S, cv::Scalar(-1));
  for (std::size_t i = 0; i < instances.size(); ++i)
    for (const auto& p : instances[i]->points) {
      const Eigen::Vector3d pc = pose.apply(p.cast<double>());
      if (pc.z() <= 0) continue;
      const auto px = camera.project(pc);
      if (!px || !camera.inside(*px)) continue;
      const int u = static_cast<int>(std::lround(px->x())), v = static_cast<int>(std::lround(px->y()));
      if (u < 0 || v < 0 || u >= camera.width || v >= camera.height) continue;
      seeds.at<uchar>(v, u) = 0;
      int& o = seedOwner.at<int>(v, u);
      if (o < 0 || static_cast<int>(i) < o) o = static_cast<int>(i);  // deterministic on shared pixels
    }
  cv::Mat owners(camera.height, camera.width, CV_32S, cv::Scalar(-1));
  if (cv::countNonZero(seeds == 0) == 0) return owners;
  cv::Mat dist, labels;
  cv::distanceTransform(seeds, dist, labels, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
  // Each seed pixel has a label of its own (DIST_LABEL_PIXEL numbers them from 1): a table from label to owner.
  std::vector<int> ownerOfLabel;
  for (int y = 0; y < seeds.rows; ++y) {
    const uchar* sd = seeds.ptr<uchar>(y);
    const int* l = labels.ptr<int>(y);
    const int* so = seedOwner.ptr<int>(y);
    for (int x = 0; x < seeds.cols; ++x)
      if (sd[x] == 0) {
        if (l[x] >= static_cast<int>(ownerOfLabel.size())) ownerOfLabel.resize(l[x] + 1, -1);
        ownerOfLabel[l[x]] = so[x];
      }
  }
  for (int y = 0; y < seeds.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    int* o = owners.ptr<int>(y);
    for (int x = 0; x < seeds.cols; ++x)
      if (l[x] >= 0 && l[x] < static_cast<int>(ownerOfLabel.size())) o[x] = ownerOfLabel[l[x]];
  }
  return owners;
}

cv::Mat classComponents(const cv::Mat& mask, int cls) {
  const std::uint16_t bit = static_cast<std::uint16_t>(1u << cls);
  cv::Mat classMask(mask.size(), CV_8U);
  for (int y = 0; y < mask.rows; ++y) {
    const std::uint16_t* m = mask.ptr<std::uint16_t>(y);
    uchar* c = classMask.ptr<uchar>(y);
    for (int x = 0; x < mask.cols; ++x) c[x] = (m[x] & bit) ? 255 : 0;
  }
  cv::Mat labels;
  cv::connectedComponents(classMask, labels, 8, CV_32S);
  return labels;
}

std::vector<int> mainComponents(const std::vector<const InstancePoints*>& instances, const geom::Camera& camera,
                                const geom::Pose& pose, const cv::Mat& mask, const cv::Mat& components, double minShare) {
  std::vector<int> out(instances.size(), 0);
  for (std::size_t i = 0; i < instances.size(); ++i) {
    std::map<int, std::size_t> count;
    forEachHit(*instances[i], camera, pose, mask, [&](int u, int v, double) { ++count[components.at<int>(v, u)]; });
    int best = 0;
    std::size_t most = 0;
    for (const auto& [label, c] : count)
      if (label != 0 && c > most) {
        best = label;
        most = c;
      }
    if (best != 0 && static_cast<double>(most) >= minShare * static_cast<double>(instances[i]->points.size())) out[i] = best;
  }
  return out;
}

Region regionOf(const InstancePoints& inst, const geom::Camera& camera, const geom::Pose& pose, const cv::Mat& mask,
                double minShare, const cv::Mat* owners, int owner, int nearPx, const cv::Mat& components) {
  const cv::Mat labels = components.empty() ? classComponents(mask, inst.cls) : components;
  const ComponentHits h = componentHits(inst, camera, pose, mask, labels, minShare);
  const std::vector<int>& chosen = h.chosen;
  cv::Mat near;
  if (nearPx > 0) {
    near = cv::Mat::zeros(mask.size(), CV_8U);
    for (const auto& q : h.pixels) cv::circle(near, q, nearPx, 255, cv::FILLED);
  }
  Region r;
  r.mask = cv::Mat::zeros(mask.size(), CV_8U);
  r.hits = static_cast<int>(h.pixels.size());
  r.components = static_cast<int>(chosen.size());
  if (!chosen.empty())
    for (int y = 0; y < mask.rows; ++y) {
      const int* l = labels.ptr<int>(y);
      const int* o = owners ? owners->ptr<int>(y) : nullptr;
      uchar* m = r.mask.ptr<uchar>(y);
      for (int x = 0; x < mask.cols; ++x)
        if (l[x] != 0 && (!o || o[x] == owner) && std::binary_search(chosen.begin(), chosen.end(), l[x])) m[x] = 255;
    }
  if (nearPx > 0) cv::bitwise_and(r.mask, near, r.mask);
  r.pixels = cv::countNonZero(r.mask);
  if (r.pixels > 0) r.box = cv::boundingRect(r.mask);
  return r;
}

std::vector<Region> wholeRegions(const std::vector<const InstancePoints*>& instances, const geom::Camera& camera,
                                 const geom::Pose& pose, const cv::Mat& mask, const cv::Mat& labels, double minShare) {
  const std::size_t n = instances.size();
  std::vector<Region> out(n);
  std::vector<std::vector<cv::Point>> hitsOf(n);
  std::map<int, std::vector<int>> ownersOf;  // component -> the instances that chose it
  for (std::size_t i = 0; i < n; ++i) {
    ComponentHits h = componentHits(*instances[i], camera, pose, mask, labels, minShare);
    out[i].hits = static_cast<int>(h.pixels.size());
    out[i].components = static_cast<int>(h.chosen.size());
    for (int label : h.chosen) ownersOf[label].push_back(static_cast<int>(i));
    hitsOf[i] = std::move(h.pixels);
  }
  for (auto& r : out) r.mask = cv::Mat::zeros(mask.size(), CV_8U);
  if (ownersOf.empty()) return out;
  // The chosen components' boxes, in one pass.
  std::map<int, cv::Rect> box;
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (l[x] == 0) continue;
      const auto it = ownersOf.find(l[x]);
      if (it == ownersOf.end()) continue;
      auto [b, fresh] = box.try_emplace(l[x], x, y, 1, 1);
      if (!fresh) b->second |= cv::Rect(x, y, 1, 1);
    }
  }
  for (const auto& [label, owners] : ownersOf) {
    const cv::Rect b = box.at(label);
    const cv::Mat lb = labels(b);
    if (owners.size() == 1) {
      out[owners[0]].mask(b).setTo(255, lb == label);
      continue;
    }
    // Split by the nearest projected point of the instances that hit it (distance transforms over its box).
    std::vector<cv::Mat> dist(owners.size());
    for (std::size_t k = 0; k < owners.size(); ++k) {
      cv::Mat seeds(b.size(), CV_8U, cv::Scalar(255));
      for (const auto& q : hitsOf[owners[k]])
        if (b.contains(q)) seeds.at<uchar>(q - b.tl()) = 0;
      cv::distanceTransform(seeds, dist[k], cv::DIST_L2, cv::DIST_MASK_5);
    }
    for (int y = 0; y < b.height; ++y) {
      const int* l = lb.ptr<int>(y);
      for (int x = 0; x < b.width; ++x) {
        if (l[x] != label) continue;
        std::size_t best = 0;
        for (std::size_t k = 1; k < owners.size(); ++k)
          if (dist[k].at<float>(y, x) < dist[best].at<float>(y, x)) best = k;
        out[owners[best]].mask.at<uchar>(y + b.y, x + b.x) = 255;
      }
    }
  }
  for (auto& r : out) {
    r.pixels = cv::countNonZero(r.mask);
    if (r.pixels > 0) r.box = cv::boundingRect(r.mask);
  }
  return out;
}

}  // namespace dm::quantify
