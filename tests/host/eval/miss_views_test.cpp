// eval's count of the frames that hold a missed defect and of those whose detector masks cover it
// (eval/miss_views.h), on a scene directory of small drawn images.
#include "eval/miss_views.h"

#include <catch2/catch_test_macros.hpp>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

using namespace dm;
namespace fs = std::filesystem;

TEST_CASE("eval counts the frames that hold a missed defect and those whose masks cover it", "[eval][mistakes]") {
  const fs::path dir = fs::temp_directory_path() / ("dm_miss_views_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "gt_masks");
  fs::create_directories(dir / "masks");
  // Defect 4 (class 2, label 3) is a 10 x 10 square; defect 7 (class 0, label 1) a 4 x 5 one beside it.
  auto frame = [&](const std::string& name, bool has4, int cover4Rows, int label4, bool has7, int label7) {
    cv::Mat truth = cv::Mat::zeros(20, 30, CV_16U), mask = cv::Mat::zeros(20, 30, CV_8U);
    if (has4) truth(cv::Rect(2, 2, 10, 10)).setTo(5);
    if (cover4Rows > 0) mask(cv::Rect(2, 2, 10, cover4Rows)).setTo(label4);
    if (has7) truth(cv::Rect(20, 5, 4, 5)).setTo(8);
    if (label7 > 0) mask(cv::Rect(20, 5, 4, 5)).setTo(label7);
    cv::imwrite((dir / "gt_masks" / name).string(), truth);
    cv::imwrite((dir / "masks" / name).string(), mask);
  };
  frame("000000.png", true, 5, 3, true, 0);   // 4: half covered, its class; 7: held, not covered
  frame("000001.png", true, 2, 3, false, 0);  // 4: a fifth covered (under 30 %)
  frame("000002.png", false, 0, 0, true, 1);  // 7: covered, its class
  frame("000003.png", true, 10, 1, true, 3);  // 4 and 7: covered with another class
  frame("000004.png", false, 0, 0, false, 0);
  frame("000006.png", false, 0, 0, true, 255);  // 7: held, its pixels the label map's ignore value: not covered
  // A frame whose label map is another size is skipped.
  cv::imwrite((dir / "gt_masks" / "000005.png").string(), cv::Mat(20, 30, CV_16U, cv::Scalar(5)));
  cv::imwrite((dir / "masks" / "000005.png").string(), cv::Mat(10, 15, CV_8U, cv::Scalar(3)));

  const auto v = eval::missViews(dir, {4, 7}, {2, 0});
  REQUIRE(v.size() == 2);
  CHECK(v.at(4).holding == 3);
  CHECK(v.at(4).detected == 2);
  CHECK(v.at(4).withClass == 1);
  CHECK(v.at(7).holding == 4);
  CHECK(v.at(7).detected == 2);
  CHECK(v.at(7).withClass == 1);

  // Without the simulator's label maps there is nothing to count.
  fs::remove_all(dir / "masks");
  CHECK(eval::missViews(dir, {4, 7}, {2, 0}).empty());
  fs::remove_all(dir);
}

TEST_CASE("the views agree on a defect when two frames or more, and half those that hold it, mask it with its class",
          "[eval]") {
  CHECK(eval::viewsAgree({2, 2, 2}));
  CHECK(eval::viewsAgree({4, 3, 2}));
  CHECK_FALSE(eval::viewsAgree({1, 1, 1}));   // one frame: a vote cannot tell it from a false detection
  CHECK_FALSE(eval::viewsAgree({2, 1, 1}));   // one of two
  CHECK_FALSE(eval::viewsAgree({2, 2, 1}));   // both, but one with another class
  CHECK_FALSE(eval::viewsAgree({5, 4, 2}));   // two of five with its class
  CHECK_FALSE(eval::viewsAgree({0, 0, 0}));
}
