// Images read from user files with OpenCV, every failure one FormatError naming the file: a stream OpenCV
// cannot decode, an exception it throws (a size over its limit), and a PNG whose header declares more pixels
// than any camera makes, refused from the header before anything is allocated.
#pragma once
#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

namespace dm::io {

constexpr long long kMaxImagePixels = 1LL << 27;  // 134 M pixels: over 16 times a 4K frame

cv::Mat decodeImage(const std::vector<unsigned char>& bytes, int flags, const std::filesystem::path& file);
cv::Mat readImage(const std::filesystem::path& file, int flags);

}  // namespace dm::io
