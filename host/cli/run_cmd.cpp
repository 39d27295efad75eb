// `defectmap run` and `defectmap demo`: the pipeline on a dataset, or on the built-in synthetic scene.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "run/config.h"
#include "run/interrupt.h"
#include "run/pipeline.h"
#include "run/progress.h"
#include "run/run_log.h"
#include "synth/synth.h"

namespace dm::cli {

namespace fs = std::filesystem;

namespace {

void addRunOptions(CLI::App* cmd, run::RunConfig& c, std::string& config) {
  cmd->add_option("--config", config, "config file (YAML or JSON; every option, see README 'Config')");
  addDeviceOption(cmd, c.device);
  cmd->add_flag("--resume", c.resume, "reuse finished stages from OUT/stages when their inputs and options are unchanged");
  cmd->add_option("--detector", c.detector, "masks (the dataset's mask files) or classical (built-in, no model)")
      ->capture_default_str()
      ->check(CLI::IsMember({"masks", "classical"}));
}

int report(const run::RunSummary& s) {
  std::FILE* out = humanOut();
  std::fprintf(out, "defectmap: %zu defects from %zu points (%zu defect points), %d frames, on %s\n", s.defects, s.points,
               s.defectPoints, s.framesUsed, s.device.c_str());
  for (const auto& st : s.stages)
    std::fprintf(out, "  %-12s %8.2f s%s\n", st.name.c_str(), st.seconds, st.resumed ? " (resumed)" : "");
  std::fprintf(out, "report: %s\n", (s.out / "report.html").string().c_str());
  run::progressEvent({{"event", "result"},
                      {"status", "complete"},
                      {"defects", s.defects},
                      {"frames_used", s.framesUsed},
                      {"device", s.device},
                      {"out", s.out.string()},
                      {"defects_json", (s.out / "defects.json").string()},
                      {"report", (s.out / "report.html").string()}});
  return 0;
}

// How to call this program in a printed next step: "defectmap" when that name on PATH is this program, else
// its full path (e.g. ./build/defectmap before `cmake --install`).
std::string selfCommand() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "defectmap";
  if (const char* path = std::getenv("PATH")) {
    std::string dirs = path;
    for (std::size_t a = 0; a <= dirs.size();) {
      const std::size_t b = std::min(dirs.find(':', a), dirs.size());
      const fs::path candidate = fs::path(dirs.substr(a, b - a)) / "defectmap";
      if (b > a && fs::equivalent(candidate, self, ec)) return "defectmap";
      a = b + 1;
    }
  }
  return self.string();
}

}  // namespace

Handler addRun(CLI::App& app) {
  auto* cmd = app.add_subcommand("run", "Run the pipeline on a dataset: defects with class, place and size in mm");
  auto c = std::make_shared<run::RunConfig>();
  auto config = std::make_shared<std::string>();
  auto scene = std::make_shared<std::string>(), out = std::make_shared<std::string>(), sparse = std::make_shared<std::string>();
  cmd->footer("Example:\n  defectmap run site/dataset.json --out site-run --device auto --progress json\n"
              "  defectmap run site --out site-run --config inspection.yaml --resume");
  cmd->add_option("SCENE", *scene, "dataset.json, or the folder holding it")->required();
  cmd->add_option("--out", *out, "run folder (created; an earlier run folder is reused)")->required();
  cmd->add_option("--sparse", *sparse, "an existing COLMAP model (text or binary) instead of reconstructing");
  addRunOptions(cmd, *c, *config);
  return [=] {
    run::RunConfig cfg = *c;
    if (!config->empty()) {
      const std::string device = cfg.device, detector = cfg.detector;
      run::applyConfigFile(*config, cfg);
      // The command line wins over the file where it was given.
      if (cmd->count("--device")) cfg.device = device;
      if (cmd->count("--detector")) cfg.detector = detector;
    }
    cfg.scene = *scene;
    cfg.out = *out;
    cfg.sparse = *sparse;
    if (!fs::exists(cfg.scene)) throw std::runtime_error(cfg.scene.string() + ": does not exist (expected dataset.json or its folder)");
    run::startRun(cfg.out);  // checks the folder, clears an earlier result, says "running" before the log starts
    const run::RunLog log(cfg.out);
    run::installInterruptHandlers();
    return report(run::runPipeline(cfg));
  };
}

Handler addDemo(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Generate the built-in synthetic scene (preset ci) and run the pipeline on it");
  auto c = std::make_shared<run::RunConfig>();
  auto config = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>("defectmap-demo");
  cmd->footer("Example:\n  defectmap demo --out demo --device ref");
  cmd->add_option("--out", *out, "demo folder: scene/ (the generated dataset) and run/ (the results)")->capture_default_str();
  addRunOptions(cmd, *c, *config);
  return [=] {
    run::RunConfig cfg = *c;
    if (!config->empty()) run::applyConfigFile(*config, cfg);
    const fs::path root = *out, scene = root / "scene";
    run::checkRunFolder(root / "run");
    if (!fs::exists(scene / "dataset.json")) {
      synth::SynthOptions so;
      so.preset = "ci";
      so.force = fs::exists(scene);
      std::fprintf(humanOut(), "demo: generating the synthetic scene in %s\n", scene.string().c_str());
      std::fflush(humanOut());
      synth::generateDataset(so, scene, {});
    } else {
      std::fprintf(humanOut(), "demo: using the scene already in %s\n", scene.string().c_str());
    }
    cfg.scene = scene / "dataset.json";
    cfg.out = root / "run";
    run::startRun(cfg.out);
    const run::RunLog log(cfg.out);
    run::installInterruptHandlers();
    const int rc = report(run::runPipeline(cfg));
    std::fprintf(humanOut(), "evaluate: %s eval --gt %s --pred %s\n", selfCommand().c_str(),
                 (scene / "gt.json").string().c_str(), (cfg.out / "defects.json").string().c_str());
    return rc;
  };
}

}  // namespace dm::cli
