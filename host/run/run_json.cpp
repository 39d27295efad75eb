#include "run_json.h"

#include <sys/resource.h>

#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>

#include "core/version.h"
#include "engine/context.h"
#include "io/atomic_write.h"
#include "run_status.h"
#include "sfm/colmap_runner.h"

namespace dm::run {

namespace fs = std::filesystem;
using nlohmann::json;

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // kB on Linux
}

void writeRunJson(const RunConfig& cfg, const DatasetInput& in, const Reconstruction& recon, const VoteResult& votes,
                  const Backend& backend, const RunSummary& s, double seconds) {
  const io::Dataset& ds = in.dataset;
  json run;
  run["format"] = "defectmap-run";
  run["status"] = "complete";
  run["ended"] = isoNowUtc();
  run["version"] = projectVersion();
  if (!gitDescribe().empty()) run["git"] = gitDescribe();
  run["options"] = cfg.toJson();
  run["device"] = s.device;
  run["versions"] = {{"defectmap", fullVersion()}, {"opencv", CV_VERSION}};
  if (const auto* ctx = backend.context()) run["versions"]["vulkan_driver"] = ctx->info().driverName + " " + ctx->info().driverInfo;
  if (recon.source.find("COLMAP") != std::string::npos || fs::exists(cfg.out / "colmap"))
    run["versions"]["colmap"] = sfm::colmapVersion(cfg.colmap);
  json skipped = json::array();
  for (std::size_t i = 0; i < ds.frames.size(); ++i)
    if (!recon.poses[i]) skipped.push_back(ds.frames[i].name);
  run["frames"] = {{"total", ds.frames.size()}, {"used", s.framesUsed}, {"skipped", skipped}};
  run["reconstruction"] = recon.report;
  run["points"] = s.points;
  run["defect_points"] = s.defectPoints;
  run["defects"] = s.defects;
  run["vote"] = {{"resumed", votes.resumed},
                 {"views", votes.stats.views},
                 {"batches", votes.stats.batches},
                 {"view_samples", votes.stats.viewSamples},
                 {"view_samples_per_point", s.viewSamplesPerPoint},
                 {"cull_cells", votes.stats.cells},
                 {"cull_cell_mm", votes.stats.cellMm},
                 {"kernel_seconds", votes.stats.kernelSeconds}};
  run["stages"] = json::array();
  for (const auto& st : s.stages) run["stages"].push_back({{"name", st.name}, {"seconds", st.seconds}, {"resumed", st.resumed}});
  run["seconds"] = seconds;
  run["peak_rss_mb"] = s.peakRssMb;
  io::writeAtomic(cfg.out / "run.json", run.dump(1) + "\n");
}

}  // namespace dm::run
