#include "io/image_file.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/format_error.h"

using namespace dm;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::Equals;

TEST_CASE("images: a forged size, a corrupt stream and an empty file are one error naming the file", "[io][image]") {
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(4, 6, CV_16U, cv::Scalar(1234)), png);
  const cv::Mat good = io::decodeImage(png, cv::IMREAD_UNCHANGED, "d.png");
  CHECK(good.cols == 6);
  CHECK(good.at<std::uint16_t>(2, 3) == 1234);
  // The header says 65535 x 65535 (OpenCV asserted on it with its own multi-line text, naming no file).
  auto forged = png;
  for (int k : {16, 20}) forged[k] = 0, forged[k + 1] = 0, forged[k + 2] = 0xff, forged[k + 3] = 0xff;
  CHECK_THROWS_WITH(io::decodeImage(forged, cv::IMREAD_UNCHANGED, "big.png"),
                    Equals("big.png: the PNG declares 65535x65535 pixels, more than any camera image (134217728 at most)"));
  // 0xffffffff x 0xffffffff: the product overflowed a 64-bit int and slipped past the check.
  for (int k : {16, 20}) forged[k] = forged[k + 1] = forged[k + 2] = forged[k + 3] = 0xff;
  CHECK_THROWS_WITH(io::decodeImage(forged, cv::IMREAD_UNCHANGED, "huge.png"),
                    ContainsSubstring("huge.png: the PNG declares 4294967295x4294967295 pixels"));
  auto cut = png;
  cut.resize(cut.size() / 2);
  // Truncated or damaged: told from the chunk structure before libpng sees it (libpng printed its own line first).
  CHECK_THROWS_WITH(io::decodeImage(cut, cv::IMREAD_UNCHANGED, "cut.png"), ContainsSubstring("cut.png: not a whole PNG: truncated"));
  auto damaged = png;
  damaged[damaged.size() - 20] ^= 0x40;  // inside the image data
  CHECK_THROWS_WITH(io::decodeImage(damaged, cv::IMREAD_UNCHANGED, "bad.png"), ContainsSubstring("fails its CRC (damaged)"));
  CHECK_THROWS_WITH(io::decodeImage({}, cv::IMREAD_UNCHANGED, "empty.png"), ContainsSubstring("empty.png: cannot be read"));
  CHECK_THROWS_AS(io::readImage("/nonexistent/x.png", cv::IMREAD_COLOR), io::FormatError);
}
