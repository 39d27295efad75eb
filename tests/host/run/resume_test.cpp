// --resume after a changed input: every stage whose inputs changed is made again, every other is read back,
// and the result is the one a fresh run on the changed inputs writes (byte for byte). Inputs changed one
// after the other: a mask file, a depth image, a pose, an option.
#include <catch2/catch_test_macros.hpp>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "run/pipeline.h"
#include "support/ci_dataset.h"

using namespace dm;
namespace fs = std::filesystem;

namespace {

struct Flags {
  std::size_t framesReused;
  bool reconstruct, densify, vote;
};

Flags flagsOf(const run::RunSummary& s) {
  auto resumed = [&](const char* name) {
    for (const auto& st : s.stages)
      if (st.name == name) return st.resumed;
    FAIL("no stage " << name);
    return false;
  };
  return {s.framesReused, resumed("reconstruct"), resumed("densify"), resumed("vote")};
}

struct Fixture {
  fs::path work = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "runs" / "resume";
  fs::path data = work / "dataset";
  run::RunConfig config(const fs::path& out, bool resume) const {
    run::RunConfig c;
    c.scene = data / "dataset.json";
    c.out = out;
    c.device = "ref";
    c.resume = resume;
    c.densifyOptions.voxelMm = voxel;
    return c;
  }
  double voxel = 2.5;
  int fresh = 0;
  // The resumed run on the changed inputs, and a fresh one beside it: the same bytes.
  Flags resumeAndCompare() {
    const auto resumed = run::runPipeline(config(work / "run", true));
    const fs::path other = work / ("fresh" + std::to_string(++fresh));
    fs::remove_all(other);
    run::runPipeline(config(other, false));
    CHECK(test::slurp(work / "run" / "defects.json") == test::slurp(other / "defects.json"));
    CHECK(test::slurp(work / "run" / "points.ply") == test::slurp(other / "points.ply"));
    return flagsOf(resumed);
  }
};

}  // namespace

TEST_CASE("run: --resume after a changed mask, depth image, pose or option equals a fresh run", "[run][resume][slow]") {
  const auto d = test::ciDataset(256, 144, 64, false);
  Fixture f;
  fs::remove_all(f.work);
  fs::create_directories(f.work);
  fs::copy(d.root, f.data, fs::copy_options::recursive);
  const auto first = run::runPipeline(f.config(f.work / "run", false));
  const std::size_t frames = 18;
  REQUIRE(first.framesUsed == static_cast<int>(frames));
  REQUIRE(first.defects > 0);

  {  // nothing changed: everything is read back
    const auto again = run::runPipeline(f.config(f.work / "run", true));
    const Flags g = flagsOf(again);
    CHECK(g.framesReused == frames);
    CHECK((g.reconstruct && g.densify && g.vote));
  }
  // One frame's mask loses its detections: that frame's product and the vote are made again.
  {
    std::ofstream(f.data / "masks" / "000004.txt", std::ios::trunc) << "";
    const Flags g = f.resumeAndCompare();
    CHECK(g.framesReused == frames - 1);
    CHECK(g.reconstruct);
    CHECK(g.densify);
    CHECK(!g.vote);
  }
  // One frame's depth moves by 6 mm over a patch: its product, the cloud and the vote.
  {
    const fs::path p = f.data / "depth" / "000007.png";
    cv::Mat depth = cv::imread(p.string(), cv::IMREAD_UNCHANGED);
    REQUIRE(depth.type() == CV_16UC1);
    cv::Mat patch = depth(cv::Rect(10, 10, 30, 30));
    patch.setTo(0, patch == 0);
    cv::add(patch, cv::Scalar(6), patch, patch > 0);
    REQUIRE(cv::imwrite(p.string(), depth));
    const Flags g = f.resumeAndCompare();
    CHECK(g.framesReused == frames - 1);
    CHECK(g.reconstruct);  // known poses do not read depth
    CHECK(!g.densify);
    CHECK(!g.vote);
  }
  // One pose moves by 3 mm: the frames stay, everything from the reconstruction on is redone.
  {
    const fs::path p = f.data / "gt_sparse" / "images.txt";
    std::ifstream in(p);
    std::ostringstream out;
    std::string line;
    bool moved = false;
    while (std::getline(in, line)) {
      if (!moved && !line.empty() && line[0] != '#') {
        std::istringstream s(line);
        std::string id, qw, qx, qy, qz;
        double tx = 0;
        s >> id >> qw >> qx >> qy >> qz >> tx;
        std::string rest;
        std::getline(s, rest);
        out.precision(17);
        out << id << ' ' << qw << ' ' << qx << ' ' << qy << ' ' << qz << ' ' << tx + 3.0 << rest << '\n';
        std::getline(in, line);  // its observations line
        out << line << '\n';
        moved = true;
        continue;
      }
      out << line << '\n';
    }
    REQUIRE(moved);
    std::ofstream(p, std::ios::trunc) << out.str();
    const Flags g = f.resumeAndCompare();
    CHECK(g.framesReused == frames);
    CHECK(!g.reconstruct);
    CHECK(!g.densify);
    CHECK(!g.vote);
  }
  // A coarser voxel: the cloud and the vote, nothing before them.
  {
    f.voxel = 3.0;
    const Flags g = f.resumeAndCompare();
    CHECK(g.framesReused == frames);
    CHECK(g.reconstruct);
    CHECK(!g.densify);
    CHECK(!g.vote);
  }
}
