#include "image_file.h"

#include <array>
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

std::uint32_t crc32(const unsigned char* p, std::size_t n) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ p[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

// The PNG's chunk structure (lengths, CRCs, IHDR first, IEND last), walked before libpng sees it, so a
// truncated or damaged file is our one-line error and not libpng's message on stderr followed by ours.
// "" when whole.
std::string pngDamage(const std::vector<unsigned char>& b) {
  std::size_t at = 8;
  bool first = true;
  while (true) {
    if (at + 12 > b.size()) return "truncated at byte " + std::to_string(b.size()) + ", before its end chunk";
    const std::uint32_t len = bigEndian32(&b[at]);
    if (len > 0x7fffffffu || at + 12 + len > b.size())
      return "truncated at byte " + std::to_string(b.size()) + ", inside a chunk";
    const std::string type(reinterpret_cast<const char*>(&b[at + 4]), 4);
    if (first && type != "IHDR") return "the first chunk is not IHDR";
    first = false;
    if (crc32(&b[at + 4], 4 + len) != bigEndian32(&b[at + 8 + len]))
      return "chunk '" + type + "' at byte " + std::to_string(at) + " fails its CRC (damaged)";
    at += 12 + len;
    if (type == "IEND") return "";
  }
}

}  // namespace

cv::Mat decodeImage(const std::vector<unsigned char>& bytes, int flags, const std::filesystem::path& file) {
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() >= 24 && std::equal(kPng, kPng + 8, bytes.begin())) {
    const long long w = bigEndian32(&bytes[16]), h = bigEndian32(&bytes[20]);
    if (static_cast<double>(w) * static_cast<double>(h) > static_cast<double>(kMaxImagePixels))
      throw FormatError(file.string() + ": the PNG declares " + std::to_string(w) + "x" + std::to_string(h) +
                        " pixels, more than any camera image (" + std::to_string(kMaxImagePixels) + " at most)");
    const std::string damage = pngDamage(bytes);
    if (!damage.empty()) throw FormatError(file.string() + ": not a whole PNG: " + damage);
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
