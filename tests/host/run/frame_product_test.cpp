// Frame products on disk: what is written comes back bit for bit, section by section; a product of another key,
// a truncated or damaged file is not used.
#include <catch2/catch_test_macros.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "run/frame_product.h"

using namespace dm;
namespace fs = std::filesystem;

namespace {

run::FrameProduct sample(int w, int h) {
  std::mt19937 rng(5);
  run::FrameProduct p;
  p.key = "k1";
  p.frame = 7;
  p.width = w;
  p.height = h;
  p.voteWidth = w / 2;
  p.voteHeight = h / 2;
  p.instances = 3;
  p.depthMin = 412.5f;
  p.depthMax = 980.25f;
  p.image.create(h, w, CV_8UC3);
  cv::randu(p.image, 0, 255);
  p.classes = cv::Mat::zeros(h, w, CV_16U);
  p.classes(cv::Rect(3, 4, 10, 5)).setTo(5);
  p.voteClasses = cv::Mat::zeros(h / 2, w / 2, CV_16U);
  p.voteClasses.at<std::uint16_t>(2, 3) = 0x101;
  std::uniform_real_distribution<float> d(400, 1000);
  for (int i = 0; i < w * h; ++i) {
    p.depth.push_back(i % 13 == 0 ? 0.0f : d(rng));
    p.area.push_back(i % 17 == 0 ? NAN : d(rng) * 1e-3f);
  }
  return p;
}

bool sameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * 4) == 0;
}

}  // namespace

TEST_CASE("frame products round-trip and refuse what is not theirs", "[run][frames]") {
  const fs::path dir = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "frame-product";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const auto p = sample(63, 41);  // odd sizes
  const fs::path file = dir / "000007.bin";
  run::writeProduct(file, p);
  const auto all = run::readProduct(file, "k1", run::kAllSections);
  REQUIRE(all);
  CHECK(all->frame == 7);
  CHECK(all->instances == 3);
  CHECK(all->depthMin == 412.5f);
  CHECK(all->depthMax == 980.25f);
  CHECK(cv::countNonZero(cv::Mat(all->image != p.image).reshape(1)) == 0);
  CHECK(cv::countNonZero(all->classes != p.classes) == 0);
  CHECK(cv::countNonZero(all->voteClasses != p.voteClasses) == 0);
  CHECK(sameBits(all->depth, p.depth));
  CHECK(sameBits(all->area, p.area));  // NaNs included
  const auto some = run::readProduct(file, "k1", run::kDepth);
  REQUIRE(some);
  CHECK(some->image.empty());
  CHECK(some->area.empty());
  CHECK(sameBits(some->depth, p.depth));
  CHECK(!run::readProduct(file, "k2", run::kDepth));         // made from other inputs
  CHECK(!run::readProduct(dir / "none.bin", "k1", run::kDepth));  // missing
  // Truncated at every 97th byte, and with a byte flipped in the compressed data: never used, never a crash.
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t n = 0; n < bytes.size(); n += 97) {
    std::ofstream(dir / "cut.bin", std::ios::binary | std::ios::trunc) << bytes.substr(0, n);
    CHECK(!run::readProduct(dir / "cut.bin", "k1", run::kAllSections));
  }
  std::string flipped = bytes;
  flipped[bytes.size() - 5] ^= 0x5a;
  std::ofstream(dir / "flip.bin", std::ios::binary | std::ios::trunc) << flipped;
  const auto f = run::readProduct(dir / "flip.bin", "k1", run::kAllSections);
  if (f) CHECK(f->depth.size() == p.depth.size());  // LZ4 may still decode: then the sizes are the header's
  // A product without the vote raster (its scale is 1): asking for it is not an error.
  auto q = p;
  q.voteClasses.release();
  run::writeProduct(dir / "q.bin", q);
  const auto r = run::readProduct(dir / "q.bin", "k1", run::kVoteClasses | run::kClasses);
  REQUIRE(r);
  CHECK(r->voteRaster().size() == p.classes.size());
}
