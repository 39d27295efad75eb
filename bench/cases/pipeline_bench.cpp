#include "pipeline_bench.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace dm::bench {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The defectmap program built beside this benchmark.
fs::path defectmapProgram() {
  const fs::path self = fs::read_symlink("/proc/self/exe");
  const fs::path p = self.parent_path() / "defectmap";
  if (!fs::exists(p)) throw std::runtime_error(p.string() + ": the defectmap program is not beside defectmap-bench");
  return p;
}

json runOnce(const fs::path& dataset, const std::string& device, const fs::path& out) {
  fs::remove_all(out);
  const std::string prog = defectmapProgram().string(), ds = dataset.string(), o = out.string();
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = open("/dev/null", O_WRONLY);  // the run's summary is in its run.json
    if (null >= 0) dup2(null, STDOUT_FILENO);
    execl(prog.c_str(), prog.c_str(), "-q", "run", ds.c_str(), "--out", o.c_str(), "--device", device.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("defectmap run " + ds + " --device " + device + " failed (see " + o + "/run.log)");
  std::ifstream in(out / "run.json");
  return json::parse(in);
}

double stageSeconds(const json& run, const std::string& name) {
  for (const auto& s : run["stages"])
    if (s["name"] == name) return s["seconds"].get<double>();
  return 0;
}

}  // namespace

PipelineResult runPipelineBench(const fs::path& dataset, const std::string& device, const fs::path& work, bool withRef) {
  const json d = runOnce(dataset, device.empty() ? "auto" : device, work / "device");
  const json r = withRef ? runOnce(dataset, "ref", work / "ref") : json();
  PipelineResult out;
  out.dataset = dataset;
  out.device = d["device"].get<std::string>();
  out.frames = d["frames"]["used"].get<int>();
  out.points = d["points"].get<std::size_t>();
  out.deviceDefects = d["defects"].get<std::size_t>();
  out.deviceSeconds = d["seconds"].get<double>();
  out.devicePeakMb = d["peak_rss_mb"].get<double>();
  out.viewSamplesPerPoint = d["vote"]["view_samples_per_point"].get<double>();
  if (withRef) {
    out.refDefects = r["defects"].get<std::size_t>();
    out.refSeconds = r["seconds"].get<double>();
    out.refPeakMb = r["peak_rss_mb"].get<double>();
  }
  for (const auto& s : d["stages"]) {
    const std::string name = s["name"].get<std::string>();
    out.stages.push_back({name, s["seconds"].get<double>(), withRef ? stageSeconds(r, name) : 0});
  }
  return out;
}

}  // namespace dm::bench
