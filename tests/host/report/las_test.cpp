// points.las byte for byte against the LAS 1.4 specification (format 7 with extra bytes): the header's fields, the
// VLRs (WKT, class lookup, extra-bytes descriptor), and every record's coordinates, classification, user data,
// colour and defect id against the cloud written.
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

TEST_CASE("points.las follows LAS 1.4 format 7 and carries every point's class, defect and colour", "[report][las]") {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> x(-2500, 7300), y(-400, 2600), z(-35, 480);
  report::LabelledCloud c;
  for (int i = 0; i < 5003; ++i) {
    c.points.emplace_back(x(rng), y(rng), z(rng));
    c.rgb.push_back({static_cast<std::uint8_t>(rng() % 256), static_cast<std::uint8_t>(rng() % 256), 255});
    const bool defect = i % 5 == 0;
    c.cls.push_back(defect ? static_cast<int>(rng() % 9) : (i % 7 == 0 ? 3 : -1));  // a voted point of no defect too
    c.instance.push_back(defect ? static_cast<int>(rng() % 70000) : -1);            // ids past 16 bits too
  }
  const fs::path file = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "las-test.las";
  fs::create_directories(file.parent_path());
  report::writeLas(file, c);
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(b.substr(0, 4) == "LASF");
  CHECK(at<std::uint16_t>(b, 6) == 16);  // WKT bit
  CHECK(at<std::uint8_t>(b, 24) == 1);
  CHECK(at<std::uint8_t>(b, 25) == 4);
  CHECK(b.substr(26, 9) == "defectmap");
  CHECK(at<std::uint16_t>(b, 94) == 375);
  const auto pointOffset = at<std::uint32_t>(b, 96);
  CHECK(at<std::uint32_t>(b, 100) == 3);
  CHECK(at<std::uint8_t>(b, 104) == 7);
  CHECK(at<std::uint16_t>(b, 105) == 40);
  CHECK(at<std::uint32_t>(b, 107) == 0);  // legacy count: zero for format 6-10
  CHECK(at<std::uint64_t>(b, 227) == 0);
  CHECK(at<std::uint64_t>(b, 235) == 0);
  CHECK(at<std::uint32_t>(b, 243) == 0);
  CHECK(at<std::uint64_t>(b, 247) == c.points.size());
  CHECK(at<std::uint64_t>(b, 255) == c.points.size());
  REQUIRE(b.size() == pointOffset + 40 * c.points.size());

  // The VLRs, walked by their headers: the WKT, the class names and the extra-bytes descriptor.
  std::size_t v = 375;
  std::string wkt, lookup, extra;
  for (int k = 0; k < 3; ++k) {
    const std::string user = b.substr(v + 2, 16).c_str();
    const auto id = at<std::uint16_t>(b, v + 18);
    const auto len = at<std::uint16_t>(b, v + 20);
    const std::string payload = b.substr(v + 54, len);
    if (user == "LASF_Projection" && id == 2112) wkt = payload;
    if (user == "LASF_Spec" && id == 0) lookup = payload;
    if (user == "LASF_Spec" && id == 4) extra = payload;
    v += 54 + len;
  }
  CHECK(v == pointOffset);
  CHECK(wkt.rfind("LOCAL_CS[", 0) == 0);
  CHECK(wkt.back() == '\0');
  REQUIRE(lookup.size() == 256 * 16);
  CHECK(at<std::uint8_t>(lookup, 64 * 16) == 64);
  CHECK(std::string(lookup.c_str() + 64 * 16 + 1) == "crack");
  CHECK(std::string(lookup.c_str() + 72 * 16 + 1) == "efflorescence");
  REQUIRE(extra.size() == 192);
  CHECK(at<std::uint8_t>(extra, 2) == 6);  // int32
  CHECK((at<std::uint8_t>(extra, 3) & 1) == 1);
  CHECK(std::string(extra.c_str() + 4) == "defect_id");
  CHECK(at<std::int64_t>(extra, 40) == -1);

  double scale[3], offset[3], mx[3], mn[3];
  for (int k = 0; k < 3; ++k) {
    scale[k] = at<double>(b, 131 + 8 * k);
    offset[k] = at<double>(b, 155 + 8 * k);
    mx[k] = at<double>(b, 179 + 16 * k);
    mn[k] = at<double>(b, 187 + 16 * k);
    CHECK(scale[k] == 1e-4);
  }
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const std::size_t r = pointOffset + 40 * i;
    INFO("point " << i);
    for (int k = 0; k < 3; ++k) {
      const double m = at<std::int32_t>(b, r + 4 * k) * scale[k] + offset[k];
      CHECK(std::abs(m * 1000 - c.points[i][k]) <= 0.05 + 1e-4 * std::abs(c.points[i][k]) * 1e-3);
      CHECK(m >= mn[k] - 1e-4);
      CHECK(m <= mx[k] + 1e-4);
    }
    CHECK(at<std::uint8_t>(b, r + 14) == 0x11);  // return 1 of 1
    const bool defect = c.instance[i] >= 0;
    CHECK(at<std::uint8_t>(b, r + 16) == (defect ? 64 + c.cls[i] : 1));
    CHECK(at<std::uint8_t>(b, r + 17) == (defect ? c.cls[i] + 1 : 0));
    CHECK(at<std::uint16_t>(b, r + 20) == 0);
    for (int k = 0; k < 3; ++k) CHECK(at<std::uint16_t>(b, r + 30 + 2 * k) == c.rgb[i][k] * 257);
    CHECK(at<std::int32_t>(b, r + 36) == (defect ? c.instance[i] : -1));
  }
  fs::remove(file);
}
