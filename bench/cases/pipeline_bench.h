// End to end: `defectmap run` on one dataset with the chosen device and with the reference kernels, side by
// side in one process; per stage the two times and their ratio, and whether the two runs found the same
// defects.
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
  std::vector<PipelineRow> stages;
  std::size_t deviceDefects = 0, refDefects = 0;
  std::string device;
};

PipelineResult runPipelineBench(const std::filesystem::path& dataset, const std::string& device,
                                const std::filesystem::path& work);

}  // namespace dm::bench
