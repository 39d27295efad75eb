// COCO and labelme readers: known compressed-RLE vectors, round trips, and the errors for bad files.
#include "detect/annotations.h"

#include <catch2/catch_test_macros.hpp>
#include <catch2/matchers/catch_matchers_string.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

using namespace dm::detect;
using Catch::Matchers::ContainsSubstring;
using Catch::Matchers::EndsWith;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;

TEST_CASE("COCO compressed RLE: known vectors both ways", "[detect][coco]") {
  // Counts and strings as pycocotools writes them (published test vectors of the format).
  const std::vector<std::pair<std::vector<std::uint32_t>, std::string>> known = {
      {{0, 6, 1, 3}, "061M"}, {{0, 6, 1}, "061"},     {{0, 6, 1, 1}, "061K"},
      {{0, 6, 1, 5}, "061O"}, {{0, 6, 1, 6}, "0610"}, {{0, 1, 1, 2, 1, 3, 1, 4, 1}, "011101010"},
      {{0, 1024}, "0PP1"}};
  for (const auto& [counts, text] : known) {
    INFO(text);
    CHECK(cocoRleToString(counts) == text);
    CHECK(cocoRleFromString(text, "t") == counts);
  }
  std::mt19937 rng(3);
  for (int k = 0; k < 200; ++k) {
    std::vector<std::uint32_t> c(1 + rng() % 20);
    for (auto& x : c) x = rng() % (k % 2 ? 100000 : 40);
    CHECK(cocoRleFromString(cocoRleToString(c), "t") == c);
  }
  CHECK_THROWS_WITH(cocoRleFromString("0~", "ann 7"), ContainsSubstring("ann 7"));
  CHECK_THROWS_AS(cocoRleFromString("0P", "t"), MaskError);  // ends inside a number
}

TEST_CASE("COCO RLE decodes column-major and checks the size", "[detect][coco]") {
  // 3x2 image (h 3, w 2): 1 background, 3 foreground, 2 background, down the columns.
  const cv::Mat m = cocoRleDecode({1, 3, 2}, 3, 2, "t");
  CHECK(m.at<std::uint8_t>(0, 0) == 0);
  CHECK(m.at<std::uint8_t>(1, 0) == 255);
  CHECK(m.at<std::uint8_t>(2, 0) == 255);
  CHECK(m.at<std::uint8_t>(0, 1) == 255);
  CHECK(m.at<std::uint8_t>(1, 1) == 0);
  CHECK_THROWS_WITH(cocoRleDecode({1, 3}, 3, 2, "ann 3"), ContainsSubstring("cover 4 pixels"));
}

TEST_CASE("COCO files: polygons, uncompressed and compressed RLE, results lists", "[detect][coco]") {
  const std::string file = R"({
    "images": [{"id": 1, "file_name": "000001.png", "width": 4, "height": 3}],
    "categories": [{"id": 7, "name": "crack"}, {"id": 9, "name": "spalling"}],
    "annotations": [
      {"id": 1, "image_id": 1, "category_id": 7, "segmentation": [[0, 0, 3, 0, 3, 2]]},
      {"id": 2, "image_id": 1, "category_id": 9, "segmentation": {"counts": [3, 3, 6], "size": [3, 4]}},
      {"id": 3, "image_id": 1, "category_id": 9, "segmentation": {"counts": "336", "size": [3, 4]}, "score": 0.2}]})";
  std::istringstream in(file);
  const auto images = readCoco(in, "ann.json", ClassMap::identity(), 0.5);
  REQUIRE(images.size() == 1);
  CHECK(images[0].key == "000001.png");
  REQUIRE(images[0].instances.size() == 2);  // the 0.2-score one is dropped
  CHECK(images[0].instances[0].cls == 0);
  CHECK(images[0].instances[0].polygons[0][1] == cv::Point2d(2.5, -0.5));  // corner origin -> pixel centres
  const cv::Mat r = rasterize(images[0].instances, 4, 3);
  CHECK(r.at<std::uint16_t>(0, 1) & 0x4);  // second column is the RLE's foreground
  CHECK((r.at<std::uint16_t>(0, 0) & 0x4) == 0);
  std::istringstream results(
      R"([{"image_id": 5, "category_id": 8, "segmentation": {"counts": "121", "size": [2, 2]}, "score": 0.9}])");
  const auto res = readCoco(results, "results.json", ClassMap::identity());
  REQUIRE(res.size() == 1);
  CHECK(res[0].key == "5");
  CHECK(res[0].instances[0].cls == 8);
}

TEST_CASE("COCO and labelme: bad input is an error naming the file and the annotation", "[detect][coco][labelme]") {
  auto coco = [](const std::string& s) {
    std::istringstream in(s);
    return readCoco(in, "bad.json", ClassMap::identity());
  };
  CHECK_THROWS_WITH(coco("{"), ContainsSubstring("bad.json: not valid JSON"));
  CHECK_THROWS_WITH(coco(R"({"images": []})"), ContainsSubstring("annotations"));
  CHECK_THROWS_WITH(
      coco(
          R"({"images": [], "annotations": [{"id": 4, "image_id": 2, "category_id": 0, "segmentation": [[0,0,1,1,2,0]]}]})"),
      ContainsSubstring("annotation 4: image_id 2 is not in"));
  CHECK_THROWS_WITH(coco(R"([{"id": 5, "image_id": 1, "category_id": 0, "segmentation": [[0,0,1,1]]}])"),
                    ContainsSubstring("at least 3 points"));
  CHECK_THROWS_WITH(coco(R"([{"id": 6, "image_id": 1, "category_id": 0, "segmentation": [[0,0,1,1,2]]}])"),
                    ContainsSubstring("even number"));
  CHECK_THROWS_WITH(
      coco(R"([{"id": 7, "image_id": 1, "category_id": 0, "segmentation": {"counts": [1, 2], "size": [2, 2]}}])"),
      ContainsSubstring("annotation 7: RLE runs cover 3 pixels"));
  CHECK_THROWS_WITH(coco(R"([{"id": 8, "image_id": 1, "category_id": 12, "segmentation": [[0,0,1,1,2,0]]}])"),
                    ContainsSubstring("not mapped"));
  std::istringstream lm(
      R"({"imageWidth": 10, "imageHeight": 10, "shapes": [{"label": "rust", "points": [[0,0],[1,1],[2,0]]}]})");
  CHECK_THROWS_WITH(readLabelme(lm, "a.json", ClassMap::identity()),
                    ContainsSubstring("a.json: shape 0: class 'rust' is not mapped"));
}

TEST_CASE("COCO: image sizes and RLE sizes are image sides, never an overflowing cast", "[detect][coco]") {
  for (const char* w : {"1e30", "-4", "2.5", "70000"}) {
    std::istringstream in(std::string(R"({"images": [{"id": 1, "file_name": "a.png", "width": )") + w +
                          R"(, "height": 3}], "categories": [{"id": 0, "name": "crack"}], "annotations": []})");
    CHECK_THROWS_WITH(readCoco(in, "c.json", ClassMap::identity()), ContainsSubstring("c.json: image a.png: width"));
  }
  std::istringstream rle(R"({"images": [{"id": 1, "file_name": "a.png", "width": 4, "height": 3}],
    "categories": [{"id": 0, "name": "crack"}],
    "annotations": [{"id": 1, "image_id": 1, "category_id": 0, "segmentation": {"counts": "525", "size": [3e20, 4]}}]})");
  CHECK_THROWS_WITH(readCoco(rle, "r.json", ClassMap::identity()), ContainsSubstring("RLE size [3e+20,4] is not two image sides"));
}

TEST_CASE("labelme: the declared size is checked before anything is drawn", "[detect][labelme]") {
  // A 500-byte file declaring a 30000 x 30000 image with a few mask shapes once made the reader allocate a
  // full-size mask per shape (about 900 MB each) before the size was compared with the image's.
  std::string shapes;
  for (int k = 0; k < 4; ++k)
    shapes += std::string(k ? "," : "") + R"({"label": "crack", "points": [[0,0],[1,1]], "shape_type": "mask", "mask": "AAAA"})";
  const std::string big = R"({"imageWidth": 30000, "imageHeight": 30000, "shapes": [)" + shapes + "]}";
  std::istringstream in(big);
  CHECK_THROWS_WITH(readLabelme(in, "big.json", ClassMap::identity(), 640, 480),
                    Equals("big.json: labelme image is 30000x30000, the RGB image is 640x480"));
  for (const char* side : {"-5", "0", "2.5", "\"ten\"", "70000", "1e12"}) {
    std::istringstream bad(std::string(R"({"imageWidth": )") + side + R"(, "imageHeight": 10, "shapes": []})");
    CHECK_THROWS_WITH(readLabelme(bad, "s.json", ClassMap::identity()),
                      StartsWith(std::string("s.json: imageWidth ")) && EndsWith("is not an image side (an integer in 1..65535)"));
  }
}

TEST_CASE("labelme: polygons, rectangles and base64 PNG masks", "[detect][labelme]") {
  cv::Mat crop = cv::Mat::zeros(3, 4, CV_8U);
  crop(cv::Rect(1, 1, 2, 2)).setTo(255);
  std::vector<std::uint8_t> png;
  cv::imencode(".png", crop, png);
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string b64;  // encode for the test file
  for (std::size_t i = 0; i < png.size(); i += 3) {
    const std::uint32_t n =
        (png[i] << 16) | ((i + 1 < png.size() ? png[i + 1] : 0) << 8) | (i + 2 < png.size() ? png[i + 2] : 0);
    b64 += abc[(n >> 18) & 63];
    b64 += abc[(n >> 12) & 63];
    b64 += i + 1 < png.size() ? abc[(n >> 6) & 63] : '=';
    b64 += i + 2 < png.size() ? abc[n & 63] : '=';
  }
  const std::string file = std::string(R"({"imagePath": "f.png", "imageWidth": 20, "imageHeight": 10, "shapes": [
      {"label": "crack", "points": [[1,1],[8,1],[8,4]], "shape_type": "polygon"},
      {"label": "efflorescence", "points": [[10,5],[14,8]], "shape_type": "rectangle"},
      {"label": "spalling", "points": [[15,2],[18,4]], "shape_type": "mask", "mask": ")") +
                           b64 + R"("}]})";
  std::istringstream in(file);
  const auto lm = readLabelme(in, "f.json", ClassMap::identity());
  REQUIRE(lm.instances.size() == 3);
  CHECK(lm.imagePath == "f.png");
  const cv::Mat r = rasterize(lm.instances, 20, 10);
  CHECK(r.at<std::uint16_t>(6, 12) == 0x100);
  CHECK(r.at<std::uint16_t>(3, 16) == 0x4);  // crop (1,1) at (15,2) -> (16,3)
  CHECK(r.at<std::uint16_t>(2, 15) == 0);
  CHECK(cv::countNonZero(r == 0x4) == 4);
}

TEST_CASE("COCO and labelme readers never crash on truncated or mangled files", "[detect][fuzz]") {
  const std::string good =
      R"({"images": [{"id": 1, "file_name": "a.png", "width": 4, "height": 3}], "categories": [{"id": 0, "name": "crack"}],
    "annotations": [{"id": 1, "image_id": 1, "category_id": 0, "segmentation": {"counts": "525", "size": [3, 4]}}]})";
  std::mt19937 rng(11);
  for (int k = 0; k < 1500; ++k) {
    std::string s = good.substr(0, rng() % (good.size() + 1));
    if (k % 2)
      for (int j = 0; j < 3; ++j)
        if (!s.empty()) s[rng() % s.size()] = static_cast<char>(32 + rng() % 95);
    std::istringstream a(s), b(s);
    try {
      readCoco(a, "f", ClassMap::identity());
    } catch (const MaskError&) {  // the only error a reader may throw
    }
    try {
      readLabelme(b, "f", ClassMap::identity());
    } catch (const MaskError&) {
    }
  }
  SUCCEED("1500 mangled files: results or MaskError, nothing else");
}
