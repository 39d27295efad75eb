// The connected components (8-connected) of a binary mask that touch an anchor: what a refined region keeps of
// a cut (the parts joined to the defect's mask), and what a crop leaves out of the other detections (those that
// are the defect's own).
#pragma once
#include <opencv2/core.hpp>

namespace dm::quantify {

// `set`, `anchor`: CV_8U of one size (non-zero inside). Returns CV_8U, 255 on the components of `set` holding at
// least one pixel of `anchor`, 0 elsewhere.
cv::Mat componentsTouching(const cv::Mat& set, const cv::Mat& anchor);

}  // namespace dm::quantify
