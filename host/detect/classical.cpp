#include "classical.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace dm::detect {

namespace {

// Median and robust sigma (1.4826 MAD) of a float image.
void robustStats(const cv::Mat& f, double& median, double& sigma) {
  std::vector<float> v(f.begin<float>(), f.end<float>());
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  median = v[v.size() / 2];
  for (auto& x : v) x = std::abs(x - static_cast<float>(median));
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  sigma = std::max(1e-6, 1.4826 * v[v.size() / 2]);
}

// Keeps components of at least `minPixels` whose principal-axis length / width is at least `minElongation`.
cv::Mat keepComponents(const cv::Mat& binary, int minPixels, double minElongation) {
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
  std::vector<char> keep(n, 0);
  std::vector<double> sx(n, 0), sy(n, 0), sxx(n, 0), syy(n, 0), sxy(n, 0), cnt(n, 0);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (!l) continue;
      cnt[l] += 1;
      sx[l] += x;
      sy[l] += y;
      sxx[l] += double(x) * x;
      syy[l] += double(y) * y;
      sxy[l] += double(x) * y;
    }
  for (int l = 1; l < n; ++l) {
    if (stats.at<int>(l, cv::CC_STAT_AREA) < minPixels) continue;
    const double mx = sx[l] / cnt[l], my = sy[l] / cnt[l];
    const double a = sxx[l] / cnt[l] - mx * mx, b = sxy[l] / cnt[l] - mx * my, c = syy[l] / cnt[l] - my * my;
    const double root = std::sqrt(std::max(0.0, (a - c) * (a - c) / 4 + b * b));
    const double l1 = (a + c) / 2 + root, l2 = std::max(1e-6, (a + c) / 2 - root);
    keep[l] = std::sqrt(l1 / l2) >= minElongation || minElongation <= 1;
  }
  cv::Mat out = cv::Mat::zeros(binary.size(), CV_8U);
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x)
      if (keep[labels.at<int>(y, x)]) out.at<std::uint8_t>(y, x) = 255;
  return out;
}

}  // namespace

std::vector<MaskInstance> detectClassical(const cv::Mat& bgr, const ClassicalOptions& o) {
  if (bgr.empty() || (bgr.channels() != 3 && bgr.channels() != 1))
    throw MaskError("classical detector: expected a colour or grey image");
  cv::Mat grey, f;
  if (bgr.channels() == 3)
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  else
    grey = bgr;
  grey.convertTo(f, CV_32F);
  // Local normalisation: remove shading and exposure (a 31-px background), keep thin structures.
  cv::Mat background;
  cv::GaussianBlur(f, background, cv::Size(0, 0), 15);
  const cv::Mat detail = f - background;
  std::vector<MaskInstance> out;

  cv::Mat response = cv::Mat::zeros(f.size(), CV_32F);
  for (int k : o.crackScalesPx) {
    cv::Mat closed;
    cv::morphologyEx(f, closed, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(k, k)));
    response = cv::max(response, closed - f);  // black top-hat: how much darker than its closing
  }
  double med, sig;
  robustStats(response, med, sig);
  cv::Mat cracks = response > med + o.crackContrast * sig;
  cracks = keepComponents(cracks, o.crackMinPixels, o.crackMinElongation);
  if (cv::countNonZero(cracks)) out.push_back({0, 0.5, {}, cracks});

  robustStats(detail, med, sig);
  cv::Mat bright = detail > med + o.brightContrast * sig;
  cv::morphologyEx(bright, bright, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 5)));
  bright = keepComponents(bright, o.brightMinPixels, 1);
  if (cv::countNonZero(bright)) out.push_back({8, 0.5, {}, bright});
  return out;
}

void PixelScore::add(const PixelScore& o) {
  predicted += o.predicted;
  predictedCorrect += o.predictedCorrect;
  truth += o.truth;
  truthFound += o.truthFound;
}

PixelScore scorePixels(const cv::Mat& predicted, const cv::Mat& truth, double tol) {
  if (predicted.size() != truth.size()) throw MaskError("scorePixels: predicted and truth sizes differ");
  auto distanceTo = [](const cv::Mat& mask) {
    cv::Mat inv = mask == 0, d;
    if (cv::countNonZero(mask) == 0) return cv::Mat(mask.size(), CV_32F, cv::Scalar(1e9));
    cv::distanceTransform(inv, d, cv::DIST_L2, cv::DIST_MASK_PRECISE);
    return d;
  };
  const cv::Mat dTruth = distanceTo(truth), dPred = distanceTo(predicted);
  PixelScore s;
  for (int y = 0; y < truth.rows; ++y)
    for (int x = 0; x < truth.cols; ++x) {
      if (predicted.at<std::uint8_t>(y, x)) {
        ++s.predicted;
        s.predictedCorrect += dTruth.at<float>(y, x) <= tol;
      }
      if (truth.at<std::uint8_t>(y, x)) {
        ++s.truth;
        s.truthFound += dPred.at<float>(y, x) <= tol;
      }
    }
  return s;
}

}  // namespace dm::detect
