// A small synthetic `ci` dataset on disk for the pipeline tests, generated once per size and seed into the
// build's test-data folder (reused by later tests in the same build), optionally with ground-truth class masks
// (from the renderer's instance masks) in place of the simulated detector's.
#pragma once
#include <filesystem>
#include <string>

namespace dm::test {

struct CiDataset {
  std::filesystem::path root, datasetJson, gtJson;
};

// `gtMasks`: the frames' masks are class label maps of the exact defects (value class + 1), in gt_labels/.
CiDataset ciDataset(int width, int height, int depthSize, bool gtMasks, std::uint64_t seed = 0,
                    const std::string& trajectory = "robot");

// A file's bytes ("" when it cannot be read).
std::string slurp(const std::filesystem::path& file);

// Runs the defectmap program with `args`; returns its exit code, stderr in `err`.
int runDefectmap(const std::string& args, std::string& err, const std::string& stdoutFile = "/dev/null");

}  // namespace dm::test
