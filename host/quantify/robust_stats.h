// Small robust statistics shared by the crack measurements.
#pragma once
#include <algorithm>
#include <vector>

namespace dm::quantify {

// The upper median (the element at size/2 in order); 0 for none.
inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace dm::quantify
