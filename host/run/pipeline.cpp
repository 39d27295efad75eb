#include "pipeline.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cluster_stage.h"
#include "core/backend.h"
#include "dataset_stage.h"
#include "device_probe.h"
#include "densify_stage.h"
#include "frames_stage.h"
#include "interrupt.h"
#include "outputs_stage.h"
#include "progress.h"
#include "quantify_stage.h"
#include "reconstruct_stage.h"
#include "run_json.h"
#include "run_status.h"
#include "vote_stage.h"

namespace dm::run {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

void prepareFolder(const fs::path& out) {
  fs::create_directories(out / "stages");
  const fs::path probe = out / ".write-test";
  std::ofstream t(probe);
  if (!t) throw std::runtime_error(out.string() + ": cannot write into the output folder");
  t.close();
  fs::remove(probe);
}

// Runs one stage: timed, and with the validation layer on, failed on any error it caused.
class Stages {
 public:
  explicit Stages(RunSummary& s) : s_(s) {}
  void use(const Backend* b) { backend_ = b; }
  template <class F>
  auto run(const char* name, F&& f) {
    throwIfInterrupted();
    const auto t0 = Clock::now();
    progressEvent({{"event", "stage"}, {"stage", name}, {"status", "start"}, {"elapsed", 0.0}});
    auto result = f();
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    s_.stages.push_back({name, seconds, false});
    progressEvent({{"event", "stage"}, {"stage", name}, {"status", "done"}, {"elapsed", std::round(seconds * 1000) / 1000}});
    if (backend_) backend_->requireNoValidationErrors("the " + std::string(name) + " stage");
    return result;
  }
  void resumed(bool r) { s_.stages.back().resumed = r; }

 private:
  RunSummary& s_;
  const Backend* backend_ = nullptr;
};

RunSummary runStages(const RunConfig& cfg);

}  // namespace

RunSummary runPipeline(const RunConfig& given) {
  RunConfig cfg = given;
  cfg.device = Backend::resolveSpec(given.device);  // run.json records the spec the run used
  try {
    cfg.check();
    startRun(cfg.out);
    return runStages(cfg);
  } catch (const std::exception& e) {
    failRun(cfg.out, e.what());
    throw;
  }
}

namespace {

RunSummary runStages(const RunConfig& cfg) {
  const auto start = Clock::now();
  RunSummary s;
  s.out = cfg.out;
  Stages stage(s);
  const DatasetInput input = stage.run("dataset", [&] { return loadInput(cfg); });
  prepareFolder(cfg.out);
  const auto backend = openBackend(cfg.device);
  stage.use(backend.get());
  s.device = backend->description();
  spdlog::info("device: {}", s.device);
  const RunContext ctx{cfg, *backend, cfg.out / "stages"};
  const FrameSet frames = stage.run("frames", [&] { return makeFrames(ctx, input); });
  s.framesReused = frames.reused();
  stage.resumed(s.framesReused == frames.frames.size());
  const Reconstruction recon = stage.run("reconstruct", [&] { return reconstruct(ctx, input, frames); });
  stage.resumed(recon.resumed);
  s.framesUsed = static_cast<int>(recon.used().size());
  const Cloud cloud = stage.run("densify", [&] { return densify(ctx, frames, recon); });
  stage.resumed(cloud.resumed);
  const VoteResult votes = stage.run("vote", [&] { return voteStage(ctx, input, frames, recon, cloud); });
  stage.resumed(votes.resumed);
  const auto clusters = stage.run("cluster", [&] { return clusterStage(ctx, cloud, votes); });
  Quantified q = stage.run("quantify", [&] { return quantifyStage(ctx, frames, recon, cloud, votes, clusters); });
  s.points = cloud.cloud.points.size();
  s.defectPoints = votes.defectPoints;
  s.defects = q.records.size();
  s.viewSamplesPerPoint = double(votes.stats.viewSamples) / std::max<std::size_t>(1, s.points);
  stage.run("outputs", [&] { return writeOutputs(ctx, input, recon, cloud, votes, q.clusters, q, {s.framesUsed, s.device}), 0; });
  s.peakRssMb = peakRssMb();
  writeRunJson(cfg, input, recon, votes, *backend, s, std::chrono::duration<double>(Clock::now() - start).count());
  return s;
}

}  // namespace

}  // namespace dm::run
