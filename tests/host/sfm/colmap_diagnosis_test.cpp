// What a COLMAP failure tells the user: the step's reason from its output (known messages explained) and
// what to try.
#include <catch2/catch_test_macros.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>

#include "sfm/colmap_diagnosis.h"
#include "support/ci_dataset.h"

using namespace dm::sfm;

TEST_CASE("a COLMAP step's failure is explained from its output", "[colmap]") {
  {
    StepDiagnosis d;
    d.line("I1217 10:48:31.100 incremental_mapper.cc:373] Loading database");
    d.line("No good initial image pair found.");
    d.line("E1217 10:48:32.000 something later");
    CHECK(d.reason().find("no image pair with enough matches") != std::string::npos);
    CHECK(d.reason().find("No good initial image pair found") != std::string::npos);
  }
  {
    StepDiagnosis d;
    d.line("Processed file [1/3]");
    d.line("F1217 12:00:00.000 camera.cc:77] Check failed: width > 0");
    CHECK(d.reason() == "COLMAP said: \"F1217 12:00:00.000 camera.cc:77] Check failed: width > 0\"");
  }
  CHECK(StepDiagnosis().reason().empty());
  CHECK(colmapAdvice("mapper").find("reconstruct.matcher: exhaustive") != std::string::npos);
  CHECK(colmapAdvice("mapper").find("known poses") != std::string::npos);
  CHECK(colmapAdvice("sequential_matcher").find("sequential_overlap") != std::string::npos);
  CHECK(nameList({"a", "b"}) == "a, b");
  CHECK(nameList({"a", "b", "c", "d", "e", "f", "g"}) == "a, b, c, d, e, ... and 2 more");
}

TEST_CASE("a failed COLMAP mapper says why, what to try and where the log is", "[colmap][cli]") {
  namespace fs = std::filesystem;
  const auto d = dm::test::ciDataset(256, 144, 64, false);
  const fs::path dir = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "colmap-fails";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A stand-in for COLMAP whose mapper fails the way COLMAP 3.8 does on images it cannot start from.
  const fs::path fake = dir / "fake-colmap";
  std::ofstream(fake) << "#!/bin/sh\n"
                         "case \"$1\" in\n"
                         "  mapper) echo 'I1217 incremental_mapper.cc:373] Finding good initial image pair'; "
                         "echo 'No good initial image pair found.'; exit 1;;\n"
                         "  *) exit 0;;\n"
                         "esac\n";
  fs::permissions(fake, fs::perms::owner_all);
  std::ofstream(dir / "config.yaml") << "reconstruct:\n  poses: colmap\n  colmap: " << fake.string() << "\n";
  std::string err;
  const int rc = dm::test::runDefectmap("-q run " + d.datasetJson.string() + " --out " + (dir / "out").string() +
                                            " --device ref --config " + (dir / "config.yaml").string(), err);
  INFO("stderr: " << err);
  CHECK(rc == 1);
  CHECK(err.find("COLMAP mapper failed (exit 1): no image pair with enough matches") != std::string::npos);
  CHECK(err.find("try reconstruct.matcher: exhaustive") != std::string::npos);
  CHECK(err.find("colmap.log") != std::string::npos);
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK(!fs::exists(dir / "out" / "defects.json"));
}
