// points.las byte for byte against the LAS 1.2 specification (format 2): the header's fields, and every
// record's coordinates, classification, user data, point source ID and colour against the cloud written.
#include "report/las.h"

#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

using namespace dm;
namespace fs = std::filesystem;

namespace {

template <class T>
T at(const std::string& b, std::size_t offset) {
  T v;
  std::memcpy(&v, b.data() + offset, sizeof(T));
  return v;
}

}  // namespace

TEST_CASE("points.las follows LAS 1.2 format 2 and carries every point's class, defect and colour", "[report][las]") {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> x(-2500, 7300), y(-400, 2600), z(-35, 480);
  report::LabelledCloud c;
  for (int i = 0; i < 5003; ++i) {
    c.points.emplace_back(x(rng), y(rng), z(rng));
    c.rgb.push_back({static_cast<std::uint8_t>(rng() % 256), static_cast<std::uint8_t>(rng() % 256), 255});
    const bool defect = i % 5 == 0;
    c.cls.push_back(defect ? static_cast<int>(rng() % 9) : (i % 7 == 0 ? 3 : -1));  // a voted point of no defect too
    c.instance.push_back(defect ? static_cast<int>(rng() % 40) : -1);
  }
  const fs::path file = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "las-test.las";
  fs::create_directories(file.parent_path());
  report::writeLas(file, c);
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(b.size() == 227 + 26 * c.points.size());
  CHECK(b.substr(0, 4) == "LASF");
  CHECK(at<std::uint8_t>(b, 24) == 1);
  CHECK(at<std::uint8_t>(b, 25) == 2);
  CHECK(b.substr(26, 9) == "defectmap");
  CHECK(at<std::uint16_t>(b, 94) == 227);
  CHECK(at<std::uint32_t>(b, 96) == 227);
  CHECK(at<std::uint32_t>(b, 100) == 0);
  CHECK(at<std::uint8_t>(b, 104) == 2);
  CHECK(at<std::uint16_t>(b, 105) == 26);
  CHECK(at<std::uint32_t>(b, 107) == c.points.size());
  CHECK(at<std::uint32_t>(b, 111) == c.points.size());
  double scale[3], offset[3], mx[3], mn[3];
  for (int k = 0; k < 3; ++k) {
    scale[k] = at<double>(b, 131 + 8 * k);
    offset[k] = at<double>(b, 155 + 8 * k);
    mx[k] = at<double>(b, 179 + 16 * k);
    mn[k] = at<double>(b, 187 + 16 * k);
    CHECK(scale[k] == 1e-4);
  }
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const std::size_t r = 227 + 26 * i;
    INFO("point " << i);
    for (int k = 0; k < 3; ++k) {
      const double m = at<std::int32_t>(b, r + 4 * k) * scale[k] + offset[k];
      CHECK(std::abs(m * 1000 - c.points[i][k]) <= 0.05 + 1e-4 * std::abs(c.points[i][k]) * 1e-3);
      CHECK(m >= mn[k] - 1e-4);
      CHECK(m <= mx[k] + 1e-4);
    }
    CHECK(at<std::uint8_t>(b, r + 14) == 0x09);  // return 1 of 1
    const bool defect = c.instance[i] >= 0;
    CHECK(at<std::uint8_t>(b, r + 15) == (defect ? 13 + c.cls[i] : 1));
    CHECK(at<std::uint8_t>(b, r + 17) == (defect ? c.cls[i] + 1 : 0));
    CHECK(at<std::uint16_t>(b, r + 18) == (defect ? c.instance[i] + 1 : 0));
    for (int k = 0; k < 3; ++k) CHECK(at<std::uint16_t>(b, r + 20 + 2 * k) == c.rgb[i][k] * 257);
  }
  fs::remove(file);
}
