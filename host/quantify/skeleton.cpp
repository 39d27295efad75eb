#include "skeleton.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc.hpp>

namespace dm::quantify {

namespace {

// Neighbours in circular order (for the crossing number), starting east, counter-clockwise in image terms.
const int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
const int kDy[8] = {0, -1, -1, -1, 0, 1, 1, 1};

bool on(const cv::Mat& s, int x, int y) { return x >= 0 && y >= 0 && x < s.cols && y < s.rows && s.at<uchar>(y, x); }

int crossingNumber(const cv::Mat& s, int x, int y) {
  int transitions = 0;
  for (int k = 0; k < 8; ++k) transitions += !on(s, x + kDx[k], y + kDy[k]) && on(s, x + kDx[(k + 1) % 8], y + kDy[(k + 1) % 8]);
  return transitions;
}

}  // namespace

namespace {

Skeleton skeletonizeWhole(const cv::Mat& region, double spurFactor) {
  cv::Mat bin = region > 0, skel;
  cv::ximgproc::thinning(bin, skel, cv::ximgproc::THINNING_ZHANGSUEN);
  cv::Mat dist;
  cv::distanceTransform(bin, dist, cv::DIST_L2, 3);

  Skeleton out;
  cv::Mat nodeId(skel.size(), CV_32S, cv::Scalar(-1));
  for (int y = 0; y < skel.rows; ++y)
    for (int x = 0; x < skel.cols; ++x) {
      if (!skel.at<uchar>(y, x)) continue;
      const int cn = crossingNumber(skel, x, y);
      int neighbours = 0;
      for (int k = 0; k < 8; ++k) neighbours += on(skel, x + kDx[k], y + kDy[k]);
      if (cn != 2 || neighbours == 0) {
        nodeId.at<int>(y, x) = static_cast<int>(out.nodes.size());
        out.nodes.emplace_back(x, y);
        out.nodeDegree.push_back(neighbours == 0 ? 0 : cn);
      }
    }
  cv::Mat visited = cv::Mat::zeros(skel.size(), CV_8U);
  // Steps to an unvisited skeleton neighbour, 4-neighbours first (a staircase is walked, not short-cut).
  auto nextOf = [&](cv::Point p, cv::Point prev, bool allowNode) -> std::optional<cv::Point> {
    for (int pass = 0; pass < 2; ++pass)
      for (int k = pass; k < 8; k += 2) {
        const cv::Point q(p.x + kDx[k], p.y + kDy[k]);
        if (q == prev || !on(skel, q.x, q.y)) continue;
        const bool isNode = nodeId.at<int>(q) >= 0;
        if (isNode && allowNode) return q;
        if (!isNode && !visited.at<uchar>(q)) return q;
      }
    return std::nullopt;
  };
  auto trace = [&](cv::Point start, cv::Point first) {
    SkeletonChain c;
    c.nodeA = nodeId.at<int>(start);
    c.pixels = {start};
    cv::Point prev = start, cur = first;
    while (true) {
      c.pixels.push_back(cur);
      if (nodeId.at<int>(cur) >= 0) {
        c.nodeB = nodeId.at<int>(cur);
        break;
      }
      visited.at<uchar>(cur) = 1;
      const auto n = nextOf(cur, prev, c.pixels.size() > 2 || nodeId.at<int>(prev) < 0);
      if (!n) break;  // cannot happen on a cn == 2 pixel, but never loop forever
      prev = cur;
      cur = *n;
    }
    return c;
  };
  for (std::size_t i = 0; i < out.nodes.size(); ++i) {
    const cv::Point p = out.nodes[i];
    for (int k = 0; k < 8; ++k) {
      const cv::Point q(p.x + kDx[k], p.y + kDy[k]);
      if (!on(skel, q.x, q.y)) continue;
      const int qn = nodeId.at<int>(q);
      if (qn >= 0) {
        if (qn > static_cast<int>(i)) out.chains.push_back({{p, q}, static_cast<int>(i), qn});  // adjacent nodes
        continue;
      }
      if (visited.at<uchar>(q)) continue;
      out.chains.push_back(trace(p, q));
    }
  }
  // Closed loops without nodes.
  for (int y = 0; y < skel.rows; ++y)
    for (int x = 0; x < skel.cols; ++x) {
      if (!skel.at<uchar>(y, x) || visited.at<uchar>(y, x) || nodeId.at<int>(y, x) >= 0) continue;
      SkeletonChain c;
      cv::Point cur(x, y), prev(-10, -10);
      while (true) {
        visited.at<uchar>(cur) = 1;
        c.pixels.push_back(cur);
        const auto n = nextOf(cur, prev, false);
        if (!n) break;
        prev = cur;
        cur = *n;
      }
      out.chains.push_back(std::move(c));
    }
  // Spur pruning.
  std::vector<int> degree(out.nodes.size(), 0);
  for (const auto& c : out.chains)
    if (c.nodeA >= 0 && c.nodeB >= 0) ++degree[c.nodeA], ++degree[c.nodeB];
  std::vector<SkeletonChain> kept;
  for (auto& c : out.chains) {
    bool spur = false;
    if (c.nodeA >= 0 && c.nodeB >= 0 && c.nodeA != c.nodeB) {
      const bool freeA = degree[c.nodeA] == 1, freeB = degree[c.nodeB] == 1;
      if (freeA != freeB) {
        const cv::Point junction = out.nodes[freeA ? c.nodeB : c.nodeA];
        const double width = 2.0 * dist.at<float>(junction);
        spur = static_cast<double>(c.pixels.size()) < spurFactor * width;
      }
    }
    if (spur)
      ++out.prunedSpurs;
    else
      kept.push_back(std::move(c));
  }
  out.chains = std::move(kept);
  return out;
}

}  // namespace

Skeleton skeletonize(const cv::Mat& region, double spurFactor) {
  CV_Assert(region.type() == CV_8UC1);
  // On the region's box with two pixels of background around it: thinning and the distance transform are
  // local, so the skeleton is the one of the whole image, found without visiting every pixel of it.
  cv::Rect box = cv::boundingRect(region);
  if (box.empty()) return {};
  box = cv::Rect(box.x - 2, box.y - 2, box.width + 4, box.height + 4) & cv::Rect(0, 0, region.cols, region.rows);
  Skeleton s = skeletonizeWhole(region(box), spurFactor);
  const cv::Point o = box.tl();
  for (auto& p : s.nodes) p += o;
  for (auto& c : s.chains)
    for (auto& p : c.pixels) p += o;
  return s;
}

std::vector<double> chainLengths(const Skeleton& sk, double cell, std::vector<std::vector<cv::Point2d>>* smoothed) {
  std::vector<double> out;
  if (smoothed) smoothed->clear();
  for (const auto& c : sk.chains) {
    const int n = static_cast<int>(c.pixels.size());
    std::vector<cv::Point2d> s(n);
    for (int i = 0; i < n; ++i) {
      const int r = std::min({4, i, n - 1 - i});
      cv::Point2d acc(0, 0);
      double ws = 0;
      for (int k = -r; k <= r; ++k) {
        const double g = std::exp(-0.5 * k * k / 2.25);
        acc += g * cv::Point2d(c.pixels[i + k]);
        ws += g;
      }
      s[i] = acc / ws;
    }
    double len = 0;
    for (int i = 0; i + 1 < n; ++i) len += cv::norm(s[i + 1] - s[i]) * cell;
    out.push_back(len);
    if (smoothed) smoothed->push_back(std::move(s));
  }
  return out;
}

SkeletonLength skeletonLength(const Skeleton& sk, double cell) {
  SkeletonLength out;
  std::vector<std::vector<cv::Point2d>> sm;
  const auto lengths = chainLengths(sk, cell, &sm);
  std::vector<cv::Point2d> ends;
  std::vector<int> deg(sk.nodes.size(), 0);
  for (const auto& c : sk.chains)
    if (c.nodeA >= 0 && c.nodeB >= 0) ++deg[c.nodeA], ++deg[c.nodeB];
  for (std::size_t k = 0; k < sk.chains.size(); ++k) {
    const auto& c = sk.chains[k];
    out.length += lengths[k];
    if (sm[k].empty()) continue;
    if (c.nodeA >= 0 && deg[c.nodeA] == 1) ends.push_back(sm[k].front() * cell);
    if (c.nodeB >= 0 && deg[c.nodeB] == 1) ends.push_back(sm[k].back() * cell);
  }
  for (std::size_t i = 0; i < ends.size(); ++i)
    for (std::size_t k = i + 1; k < ends.size(); ++k) out.endToEnd = std::max(out.endToEnd, cv::norm(ends[i] - ends[k]));
  return out;
}

}  // namespace dm::quantify
