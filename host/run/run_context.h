// What every stage of a run is handed besides the results of the stages before it: the options, the backend
// the kernels run on, and where cached stage results live.
#pragma once
#include <filesystem>

#include "config.h"
#include "core/backend.h"

namespace dm::run {

struct RunContext {
  const RunConfig& config;
  Backend& backend;
  std::filesystem::path stages;  // OUT/stages: cached results, keyed by their inputs and options
};

}  // namespace dm::run
