// Runs the installed library's pipeline on a dataset with the reference kernels and prints what it found.
#include <cstdio>
#include <exception>

#include "run/pipeline.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: run_pipeline DATASET OUT\n");
    return 2;
  }
  try {
    dm::run::RunConfig cfg;
    cfg.scene = argv[1];
    cfg.out = argv[2];
    cfg.device = "ref";
    const dm::run::RunSummary s = dm::run::runPipeline(cfg);
    std::printf("downstream: %zu defects from %zu points, %d frames\n", s.defects, s.points, s.framesUsed);
    return s.defects > 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "downstream: error: %s\n", e.what());
    return 1;
  }
}
