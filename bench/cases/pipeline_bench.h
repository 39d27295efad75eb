// End to end: `defectmap run` on each dataset, once with the chosen device and once with the reference
// kernels, each run a child process of the defectmap program beside this one (so its peak memory is its
// own). Per dataset and stage: seconds, seconds per frame, the two runs' ratio; the vote's view-samples per
// point; peak RSS; whether both runs found the same defects.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace dm::bench {

struct PipelineRow {
  std::string stage;
  double deviceSeconds = 0, refSeconds = 0;
};

struct PipelineResult {
  std::filesystem::path dataset;
  int frames = 0;
  std::vector<PipelineRow> stages;
  std::size_t deviceDefects = 0, refDefects = 0, points = 0;
  double deviceSeconds = 0, refSeconds = 0;
  double devicePeakMb = 0, refPeakMb = 0;
  double viewSamplesPerPoint = 0;
  std::string device;
};

// `withRef` false: the device run alone.
PipelineResult runPipelineBench(const std::filesystem::path& dataset, const std::string& device,
                                const std::filesystem::path& work, bool withRef);

}  // namespace dm::bench
