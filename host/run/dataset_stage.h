// The dataset stage of `run`: dataset.json loaded and checked (every named file exists, cameras valid, masks
// present where the detector needs them), the class map the masks are read with, and the key of the rig (both
// cameras, the extrinsic, the depth unit and invalid values) that every frame product depends on.
#pragma once
#include <string>

#include "config.h"
#include "detect/masks.h"
#include "io/dataset.h"

namespace dm::run {

struct DatasetInput {
  io::Dataset dataset;
  detect::ClassMap classes;  // the masks' class ids and names -> the nine classes
  std::string classKey;      // what the class map was made from (model names and aliases)
  std::string rigKey;
};

DatasetInput loadInput(const RunConfig& config);

}  // namespace dm::run
