#include "pipeline_bench.h"

#include "run/pipeline.h"

namespace dm::bench {

namespace fs = std::filesystem;

PipelineResult runPipelineBench(const fs::path& dataset, const std::string& device, const fs::path& work) {
  auto once = [&](const std::string& dev, const std::string& name) {
    run::RunConfig c;
    c.scene = dataset;
    c.out = work / name;
    c.device = dev;
    fs::remove_all(c.out);
    return run::runPipeline(c);
  };
  const auto d = once(device.empty() ? "auto" : device, "device");
  const auto r = once("ref", "ref");
  PipelineResult out;
  out.device = d.device;
  out.deviceDefects = d.defects;
  out.refDefects = r.defects;
  for (std::size_t i = 0; i < d.stages.size() && i < r.stages.size(); ++i)
    out.stages.push_back({d.stages[i].name, d.stages[i].seconds, r.stages[i].seconds});
  return out;
}

}  // namespace dm::bench
