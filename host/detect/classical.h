// A classical detector for when no model output exists (the built-in demo, quick looks): dark thin structures
// as cracks (multi-scale black top-hat on the locally normalised grey image, a threshold, and only elongated
// components kept), bright blobs as efflorescence (a threshold above the local background, morphology, a
// minimum area). It is honest, not good: see the CrackForest figure in tests/host/detect/classical_test.cpp.
#pragma once
#include <opencv2/core.hpp>
#include <vector>

#include "masks.h"

namespace dm::detect {

struct ClassicalOptions {
  std::vector<int> crackScalesPx = {7, 13, 21};  // top-hat structuring element sizes (px)
  double crackContrast = 2.0;                    // top-hat response above median + crackContrast * MAD (robust sigma)
  int crackMinPixels = 20;                       // smaller components are dropped
  double crackMinElongation = 3;                 // component length / width (from its principal axes) at least this
  double brightContrast = 4.0;                   // efflorescence: above the local background by this many robust sigmas
  int brightMinPixels = 400;
};

// Instances (raster masks at the image's size): at most one crack and one efflorescence instance per image.
std::vector<MaskInstance> detectClassical(const cv::Mat& bgr, const ClassicalOptions& options = {});

// Pixel precision, recall and F1 with a distance tolerance (the usual crack-segmentation protocol): a predicted
// pixel is correct within `tolerancePx` of a ground-truth pixel, a ground-truth pixel is found within it of a
// predicted one. Counts are returned so several images can be pooled.
struct PixelScore {
  double predicted = 0, predictedCorrect = 0, truth = 0, truthFound = 0;
  void add(const PixelScore& o);
  double precision() const { return predicted > 0 ? predictedCorrect / predicted : 0; }
  double recall() const { return truth > 0 ? truthFound / truth : 0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0;
  }
};
PixelScore scorePixels(const cv::Mat& predicted, const cv::Mat& truth, double tolerancePx);

}  // namespace dm::detect
