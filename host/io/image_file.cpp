#include "image_file.h"

#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "format_error.h"

namespace dm::io {

namespace {

std::uint32_t bigEndian32(const unsigned char* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) | p[3];
}

}  // namespace

cv::Mat decodeImage(const std::vector<unsigned char>& bytes, int flags, const std::filesystem::path& file) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 24 && std::equal(kPng, kPng + 8, bytes.begin())) {
    const long long w = bigEndian32(&bytes[16]), h = bigEndian32(&bytes[20]);
    if (w * h > kMaxImagePixels)
      throw FormatError(file.string() + ": the PNG declares " + std::to_string(w) + "x" + std::to_string(h) +
                        " pixels, more than any camera image (" + std::to_string(kMaxImagePixels) + " at most)");
  }
  cv::Mat m;
  try {
    if (!bytes.empty()) m = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    throw FormatError(file.string() + ": cannot be read as an image (OpenCV: " + e.err + ")");
  }
  if (m.empty()) throw FormatError(file.string() + ": cannot be read as an image (missing or corrupt)");
  return m;
}

cv::Mat readImage(const std::filesystem::path& file, int flags) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw FormatError(file.string() + ": cannot be read as an image (missing or corrupt)");
  const std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return decodeImage(bytes, flags, file);
}

}  // namespace dm::io
