#include "mask_components.h"

#include <opencv2/imgproc.hpp>
#include <vector>

namespace dm::quantify {

cv::Mat componentsTouching(const cv::Mat& set, const cv::Mat& anchor) {
  cv::Mat labels;
  const int n = cv::connectedComponents(set != 0, labels, 8, CV_32S);
  std::vector<char> keep(n, 0);
  for (int y = 0; y < set.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    const uchar* a = anchor.ptr<uchar>(y);
    for (int x = 0; x < set.cols; ++x)
      if (l[x] > 0 && a[x]) keep[l[x]] = 1;
  }
  cv::Mat out(set.size(), CV_8U);
  for (int y = 0; y < set.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    uchar* o = out.ptr<uchar>(y);
    for (int x = 0; x < set.cols; ++x) o[x] = l[x] > 0 && keep[l[x]] ? 255 : 0;
  }
  return out;
}

}  // namespace dm::quantify
