// defectmap-bench: every registered kernel on the GPU path and on its reference (and a peer library where one
// exists), verified before timing. Prints a table; --json FILE writes the same rows.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cases/cases.h"
#include "cases/cluster_bench.h"
#include "cases/pipeline_bench.h"
#include "cases/vote_bench.h"
#include "engine/context.h"
#include "harness.h"

using namespace dm;

namespace {

// The kernels' table: each against its reference and peer, with GB/s and the fraction of the copy roof.
int kernelSection(engine::Context& ctx, const bench::Options& opt, nlohmann::json& j, double& roof) {
  std::vector<bench::Case> cases;
  for (auto& c : bench::copyCases(ctx)) cases.push_back(std::move(c));
  for (auto& c : bench::areaIntegrateCases(ctx)) cases.push_back(std::move(c));
  if (opt.selects("depth_warp") || opt.selects("scale_map"))
    for (auto& c : bench::scaleCases(ctx)) cases.push_back(std::move(c));
  const auto rows = bench::runCases(cases, opt);
  roof = 0;  // the copy kernel's best GB/s in this run
  for (const auto& r : rows)
    if (r.kernel == "copy") roof = std::max(roof, r.gbps());
  const auto& info = ctx.info();
  std::printf("device: %s (%s %s), Vulkan %s; %d reps, medians\n", info.name.c_str(), info.driverName.c_str(),
              info.driverInfo.c_str(), engine::versionString(info.apiVersion).c_str(), opt.reps);
  std::printf("%-15s %-18s %10s %10s %10s %8s %10s %8s %7s %8s  %s\n", "kernel", "size", "gpu ms", "wall ms",
              "ref ms", "ref/gpu", "peer ms", "GB/s", "of copy", "", "verify");
  j["device"] = {{"name", info.name},
                 {"driver", info.driverName},
                 {"driver_info", info.driverInfo},
                 {"api", engine::versionString(info.apiVersion)}};
  j["reps"] = opt.reps;
  j["copy_roof_gbps"] = roof;
  j["rows"] = nlohmann::json::array();
  int bad = 0;
  for (const auto& r : rows) {
    const double ratio = r.gpuNs > 0 ? r.refNs / r.gpuNs : 0;
    const double ofCopy = roof > 0 ? r.gbps() / roof : 0;
    char peer[32] = "-";
    if (!r.peerName.empty()) std::snprintf(peer, sizeof peer, "%.3f", r.peerNs / 1e6);
    char of[16] = "-";
    if (roof > 0) std::snprintf(of, sizeof of, "%.0f%%", 100 * ofCopy);
    std::string figures;
    nlohmann::json fj = nlohmann::json::object();
    for (const auto& [name, value] : r.figures) {
      char f[64];
      std::snprintf(f, sizeof f, "  %s %.4g", name.c_str(), value);
      figures += f;
      fj[name] = value;
    }
    std::printf("%-15s %-18s %10.3f %10.3f %10.3f %8.2f %10s %8.2f %7s %8s  %s%s\n", r.kernel.c_str(), r.size.c_str(),
                r.gpuNs / 1e6, r.wallNs / 1e6, r.refNs / 1e6, ratio, peer, r.gbps(), of,
                r.peerName.empty() ? "" : r.peerName.c_str(), r.verdict.c_str(), figures.c_str());
    bad += r.verdict != "ok";
    j["rows"].push_back({{"kernel", r.kernel},
                         {"size", r.size},
                         {"bytes", r.bytes},
                         {"gpu_ns", r.gpuNs},
                         {"wall_ns", r.wallNs},
                         {"ref_ns", r.refNs},
                         {"ref_over_gpu", ratio},
                         {"peer", r.peerName},
                         {"peer_ns", r.peerNs},
                         {"gbps", r.gbps()},
                         {"fraction_of_copy", ofCopy},
                         {"figures", fj},
                         {"verify", r.verdict}});
  }
  std::printf(
      "ref/gpu > 1: the GPU path is faster. 'of copy': achieved GB/s over the copy kernel's on this device.\n");

  return bad;
}

int voteSection(engine::Context& ctx, const std::vector<std::size_t>& votePoints, const std::vector<std::size_t>& voteViews,
                bool voteRefAll, double roof, nlohmann::json& j) {
  int bad = 0;
  {
    if (votePoints.size() != voteViews.size())
      throw std::invalid_argument("--vote-points and --vote-views need the same count");
    std::vector<std::pair<std::size_t, std::size_t>> sizes;
    for (std::size_t i = 0; i < votePoints.size(); ++i) sizes.push_back({votePoints[i], voteViews[i]});
    std::vector<bench::VoteRow> vrows;
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      auto r = bench::runVoteBench(ctx, {sizes[i]}, voteRefAll || i < 2, bench::VoteOrder::Grid);
      vrows.push_back(r[0]);
    }
    // The second size (the 10^6 points of the default) once more with the points in random order.
    if (!sizes.empty())
      vrows.push_back(bench::runVoteBench(ctx, {sizes[std::min<std::size_t>(1, sizes.size() - 1)]}, true,
                                          bench::VoteOrder::Random)[0]);
    std::printf(
        "\nproject_vote (untracked points, depth test; masks 1920x1080, depth 480x270; batches as large as one "
        "binding allows, up to 64 views; every view against every point; points in the voting grid's order, as the "
        "pipeline uploads them, or in random order)\n");
    std::printf("%10s %7s %7s %8s %11s %11s %11s %8s %14s %16s %8s  %s\n", "points", "views", "order", "batches",
                "gpu ms", "wall ms", "ref ms", "ref/gpu", "points/s (gpu)", "samples/s (gpu)", "of copy", "verify");
    nlohmann::json vj = nlohmann::json::array();
    for (const auto& r : vrows) {
      const double samples = double(r.points) * r.views;
      char ref[32] = "-", ratio[32] = "-";
      if (r.refMs > 0) {
        std::snprintf(ref, sizeof ref, "%.1f", r.refMs);
        std::snprintf(ratio, sizeof ratio, "%.2f", r.refMs / r.gpuMs);
      }
      // Bytes a view-sample must touch: the point (16 B, read once per view batch from cache in practice, not
      // counted), one mask word and one depth value (4 + 4 B): a lower bound on traffic.
      const double gbps = samples * 8 / (r.gpuMs * 1e6);
      char of[16] = "-";
      if (roof > 0) std::snprintf(of, sizeof of, "%.1f%%", 100 * gbps / roof);
      const char* order = r.order == bench::VoteOrder::Grid ? "grid" : "random";
      std::printf("%10zu %7zu %7s %8d %11.1f %11.1f %11s %8s %14.3g %16.3g %8s  %s\n", r.points, r.views, order,
                  r.batches, r.gpuMs, r.wallMs, ref, ratio, r.points / (r.gpuMs / 1e3), samples / (r.gpuMs / 1e3), of,
                  r.refMs > 0 ? (r.verified ? "ok" : "MISMATCH") : "-");
      bad += r.refMs > 0 && !r.verified;
      vj.push_back({{"points", r.points},
                    {"views", r.views},
                    {"order", order},
                    {"batches", r.batches},
                    {"gpu_ms", r.gpuMs},
                    {"wall_ms", r.wallMs},
                    {"ref_ms", r.refMs},
                    {"ref_over_gpu", r.refMs > 0 ? r.refMs / r.gpuMs : 0.0},
                    {"verified", r.verified},
                    {"view_samples_per_s", samples / (r.gpuMs / 1e3)},
                    {"bytes", samples * 8},
                    {"gbps", gbps},
                    {"fraction_of_copy", roof > 0 ? gbps / roof : 0.0}});
    }
    j["project_vote"] = vj;
  }

  return bad;
}

void clusterSection(const std::vector<std::size_t>& clusterSizes, nlohmann::json& j) {
  {
    const auto crows = bench::runClusterBench(clusterSizes);
    std::printf("\nclustering (CPU): eps 3 mm, minPts 5, crack-like points; peak = max RSS above the run's start\n");
    std::printf("%10s %12s %9s %12s %9s %10s %12s %9s %8s %9s\n", "points", "dbscan ms", "peak MB", "full ms",
                "peak MB", "clusters", "peer ms", "peak MB", "peer/us", "agree");
    nlohmann::json cj = nlohmann::json::array();
    for (std::size_t i = 0; i < crows.size(); ++i) {
      const auto& r = crows[i];
      char peerMs[24] = "-", peerMb[24] = "-", ratio[24] = "-";
      if (!r.peer.empty()) {
        std::snprintf(peerMs, sizeof peerMs, "%.1f", r.peerMs);
        std::snprintf(peerMb, sizeof peerMb, "%.1f", r.peerPeakMb);
        std::snprintf(ratio, sizeof ratio, "%.2f", r.peerMs / r.dbscanMs);
      }
      std::printf("%10zu %12.1f %9.1f %12.1f %9.1f %10d %12s %9s %8s %8.2f%%\n", r.points, r.dbscanMs, r.dbscanPeakMb,
                  r.fullMs, r.fullPeakMb, r.clusters, peerMs, peerMb, ratio, 100 * r.agreement);
      nlohmann::json row = {{"points", r.points},
                            {"eps", r.eps},
                            {"dbscan_ms", r.dbscanMs},
                            {"dbscan_peak_mb", r.dbscanPeakMb},
                            {"full_ms", r.fullMs},
                            {"full_peak_mb", r.fullPeakMb},
                            {"clusters", r.clusters},
                            {"instances", r.instances},
                            {"peer", r.peer},
                            {"peer_ms", r.peerMs},
                            {"peer_peak_mb", r.peerPeakMb},
                            {"peer_clusters", r.peerClusters},
                            {"agreement", r.agreement}};
      if (i > 0)
        row["growth_exponent"] =
            std::log(r.dbscanMs / crows[i - 1].dbscanMs) / std::log(double(r.points) / crows[i - 1].points);
      cj.push_back(row);
    }
    if (crows.size() > 1)
      std::printf("dbscan time grows as n^%.2f from %zu to %zu points\n",
                  std::log(crows.back().dbscanMs / crows.front().dbscanMs) /
                      std::log(double(crows.back().points) / crows.front().points),
                  crows.front().points, crows.back().points);
    j["cluster"] = cj;
  }
}

// `defectmap run` on each dataset (child processes): seconds per frame of each stage, peak memory, the vote's
// view-samples per point, the reference kernels beside the device.
int pipelineSection(const std::vector<std::string>& scenes, const std::string& device, const std::string& work,
                    bool withRef, nlohmann::json& j) {
  int bad = 0;
  nlohmann::json all = nlohmann::json::array();
  for (std::size_t k = 0; k < scenes.size(); ++k) {
    std::fprintf(stderr, "bench: pipeline on %s\n", scenes[k].c_str());
    const auto p = bench::runPipelineBench(scenes[k], device, std::filesystem::path(work) / std::to_string(k), withRef);
    std::printf("\npipeline on %s: %d frames, %zu points, %.1f view-samples per point in the vote, peak %.0f MB%s\n",
                scenes[k].c_str(), p.frames, p.points, p.viewSamplesPerPoint, p.devicePeakMb,
                withRef ? (", reference kernels peak " + std::to_string(int(p.refPeakMb)) + " MB").c_str() : "");
    std::printf("%-12s %10s %12s %10s %8s   (%s)\n", "stage", "device s", "s per frame", "ref s", "ref/dev", p.device.c_str());
    nlohmann::json pj = nlohmann::json::array();
    for (const auto& r : p.stages) {
      std::printf("%-12s %10.2f %12.3f %10.2f %8.2f\n", r.stage.c_str(), r.deviceSeconds, r.deviceSeconds / std::max(1, p.frames),
                  r.refSeconds, r.deviceSeconds > 0 && withRef ? r.refSeconds / r.deviceSeconds : 0);
      pj.push_back({{"stage", r.stage}, {"device_s", r.deviceSeconds}, {"device_s_per_frame", r.deviceSeconds / std::max(1, p.frames)},
                    {"ref_s", r.refSeconds}});
    }
    std::printf("%-12s %10.2f %12.3f %10.2f\n", "total", p.deviceSeconds, p.deviceSeconds / std::max(1, p.frames), p.refSeconds);
    if (withRef) {
      std::printf("defects: %zu on the device, %zu on the reference kernels%s\n", p.deviceDefects, p.refDefects,
                  p.deviceDefects == p.refDefects ? "" : "  MISMATCH");
      bad += p.deviceDefects != p.refDefects;
    }
    all.push_back({{"scene", scenes[k]}, {"frames", p.frames}, {"points", p.points}, {"stages", pj},
                   {"seconds", p.deviceSeconds}, {"ref_seconds", p.refSeconds}, {"peak_rss_mb", p.devicePeakMb},
                   {"ref_peak_rss_mb", p.refPeakMb}, {"view_samples_per_point", p.viewSamplesPerPoint},
                   {"defects_device", p.deviceDefects}, {"defects_ref", p.refDefects}});
  }
  j["pipeline"] = all;
  return bad;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"defectmap-bench: GPU kernels vs their CPU references vs peer libraries"};
  bench::Options opt;
  std::string device, jsonPath;
  app.add_option("--device", device, "device spec: auto, gpu, lavapipe, or an index");
  app.add_option("--reps", opt.reps, "repetitions per case (median reported)")->check(CLI::PositiveNumber);
  app.add_option("--filter", opt.filter,
                 "only kernels whose name contains one of these comma-separated parts (copy, the roof, always runs)");
  app.add_option("--json", jsonPath, "also write the rows as JSON to this file");
  std::vector<std::size_t> clusterSizes{100000, 1000000};
  std::vector<std::size_t> votePoints{100000, 1000000, 1000000}, voteViews{100, 100, 700};
  bool voteRefAll = false;
  app.add_option("--vote-points", votePoints, "project_vote: point counts (paired with --vote-views)")
      ->capture_default_str();
  app.add_option("--vote-views", voteViews, "project_vote: view counts")->capture_default_str();
  app.add_flag("--vote-ref-all", voteRefAll,
               "project_vote: time the reference at every size (slow), not only the first two");
  app.add_option("--cluster-points", clusterSizes, "point counts for the clustering benchmark")->capture_default_str();
  std::vector<std::string> pipelineScenes;
  std::string pipelineWork = "bench-pipeline";
  bool pipelineNoRef = false, pipelineOnly = false;
  app.add_option("--pipeline", pipelineScenes, "also run `defectmap run` on these datasets, device vs reference kernels");
  app.add_option("--pipeline-work", pipelineWork, "folder for those runs")->capture_default_str();
  app.add_flag("--pipeline-no-ref", pipelineNoRef, "run the pipeline on the device only");
  app.add_flag("--pipeline-only", pipelineOnly, "skip the kernel, vote and clustering tables");
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::warn);

  try {
    nlohmann::json j;
    int bad = 0;
    if (!pipelineOnly) {
      // First: the clustering cases measure memory in forked children, and libgomp does not survive a fork
      // once its thread pool is running (the later cases start it).
      if (opt.selects("cluster"))
        clusterSection(clusterSizes, j);
      engine::ContextOptions co;
      co.device = device;
      engine::Context ctx(co);
      double roof = 0;
      bad += kernelSection(ctx, opt, j, roof);
      if (opt.selects("project_vote")) {
        if (votePoints.size() != voteViews.size())
          throw std::invalid_argument("--vote-points and --vote-views need the same count");
        bad += voteSection(ctx, votePoints, voteViews, voteRefAll, roof, j);
      }
    }
    if (!pipelineScenes.empty()) bad += pipelineSection(pipelineScenes, device, pipelineWork, !pipelineNoRef, j);
    if (!jsonPath.empty()) {
      std::ofstream out(jsonPath);
      out << j.dump(2) << "\n";
      if (!out) throw std::runtime_error("cannot write " + jsonPath);
    }
    return bad ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "defectmap-bench: error: %s\n", e.what());
    return 1;
  }
}
