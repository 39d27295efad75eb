// What a run reports when it ends (the CLI prints it, run.json records it): stage times, counts, the device.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace dm::run {

struct StageTime {
  std::string name;
  double seconds = 0;
  bool resumed = false;
};

struct RunSummary {
  std::filesystem::path out;
  std::vector<StageTime> stages;
  std::size_t defects = 0, points = 0, defectPoints = 0;
  int framesUsed = 0;
  std::size_t framesReused = 0;    // frame products an earlier run made that were still valid (--resume)
  std::string device;
  double viewSamplesPerPoint = 0;  // the vote's tested (point, view) pairs per point (0 when resumed)
  double peakRssMb = 0;            // of the process, at the end of the run
};

}  // namespace dm::run
