// The pipeline end to end on small synthetic `ci` scenes: the GPU path and the reference kernels agree, two
// runs give identical defects.json, --resume reuses the stages, and with exact masks the measurements match
// the ground truth.
#include <catch2/catch_test_macros.hpp>
#include <filesystem>
#include <regex>
#include <fstream>
#include <nlohmann/json.hpp>
#include <map>
#include <sstream>

#include <Eigen/Geometry>

#include "io/colmap_model.h"
#include "report/ply.h"
#include "run/pipeline.h"
#include "run/stage_cache.h"
#include "core/classes.h"
#include "support/ci_dataset.h"

using namespace dm;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

run::RunConfig config(const fs::path& scene, const fs::path& out, const std::string& device) {
  run::RunConfig c;
  c.scene = scene;
  c.out = out;
  c.device = device;
  return c;
}

fs::path freshOut(const std::string& name) {
  const fs::path out = fs::path(DEFECTMAP_TEST_CACHE_DIR) / "runs" / name;
  fs::remove_all(out);
  return out;
}

}  // namespace

TEST_CASE("run: the GPU path and the reference kernels give the same defects; runs repeat exactly; resume reuses stages",
          "[run][slow]") {
  const auto ds = test::ciDataset(512, 288, 128, false);
  const auto gpuOut = freshOut("gpu"), refOut = freshOut("ref"), again = freshOut("gpu-again");
  const auto g = run::runPipeline(config(ds.datasetJson, gpuOut, "lavapipe"));
  const auto r = run::runPipeline(config(ds.datasetJson, refOut, "ref"));
  for (const char* f : {"defects.json", "points.ply", "inspection_map.png", "inspection_map.svg", "report.html", "defects.ifc",
                        "run.json", "sparse/images.txt"})
    CHECK(fs::exists(gpuOut / f));
  // The report is for people: class labels ("rebar exposure", not "rebar_exposure") and no "-0".
  const std::string html = test::slurp(gpuOut / "report.html");
  for (const auto& c : kClasses)
    if (c.name != c.label) CHECK(html.find(">" + std::string(c.name) + "<") == std::string::npos);
  CHECK(!std::regex_search(html, std::regex(R"([ >]-0(\.0+)?[,<])")));
  // Self-contained and offline: the map inline (every defect's group), a card with its crop per defect, nothing
  // fetched from the network.
  {
    const json defs = json::parse(test::slurp(gpuOut / "defects.json"))["defects"];
    CHECK(html.find("<div id=map>") != std::string::npos);
    for (const auto& d : defs) {
      const std::string id = std::to_string(d["id"].get<int>());
      CHECK(html.find("<g class=\"defect\" id=\"defect-" + id + "\"") != std::string::npos);
      const auto card = html.find("<div class=defect id=\"d" + id + "\">");
      REQUIRE(card != std::string::npos);
      CHECK(html.find("data:image/jpeg;base64,", card) < html.find("</div>", card));
    }
    CHECK(!std::regex_search(html, std::regex(R"re((src|href)\s*=\s*"?(https?:)?//)re")));
    CHECK(html.find("url(http") == std::string::npos);
    CHECK(html.find("@media print") != std::string::npos);
  }
  // The map's SVG: one group per defect with its id and class, labels clear of one another inside the surfaces,
  // surfaces named by orientation.
  {
    const std::string svg = test::slurp(gpuOut / "inspection_map.svg");
    const json defs = json::parse(test::slurp(gpuOut / "defects.json"))["defects"];
    std::map<int, std::string> groups;
    const std::regex group(R"re(<g class="defect" id="defect-(\d+)" data-id="(\d+)" data-class="([a-z_]+)">)re");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), group); it != std::sregex_iterator(); ++it) {
      CHECK((*it)[1] == (*it)[2]);
      CHECK(groups.emplace(std::stoi((*it)[2]), (*it)[3]).second);  // once
    }
    CHECK(groups.size() == defs.size());
    for (const auto& d : defs) CHECK(groups[d["id"].get<int>()] == d["class_name"].get<std::string>());
    struct Box { int x, y, w, h; };
    std::vector<Box> labels, surfaces;
    const std::regex label(R"re(data-box="(-?\d+) (-?\d+) (\d+) (\d+)")re");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), label); it != std::sregex_iterator(); ++it)
      labels.push_back({std::stoi((*it)[1]), std::stoi((*it)[2]), std::stoi((*it)[3]), std::stoi((*it)[4])});
    const std::regex surface(R"re(<rect class="surface" data-plane="\d+" x="(\d+)" y="(\d+)" width="(\d+)" height="(\d+)")re");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), surface); it != std::sregex_iterator(); ++it)
      surfaces.push_back({std::stoi((*it)[1]), std::stoi((*it)[2]), std::stoi((*it)[3]), std::stoi((*it)[4])});
    CHECK(labels.size() == defs.size());
    REQUIRE(!surfaces.empty());
    for (std::size_t i = 0; i < labels.size(); ++i) {
      const Box& a = labels[i];
      bool inside = false;
      for (const Box& s : surfaces) inside |= a.x >= s.x && a.y >= s.y && a.x + a.w <= s.x + s.w && a.y + a.h <= s.y + s.h;
      CHECK(inside);
      for (std::size_t k = 0; k < i; ++k) {
        const Box& b = labels[k];
        CHECK(!(a.x < b.x + b.w && b.x < a.x + a.w && a.y < b.y + b.h && b.y < a.y + a.h));
      }
    }
    CHECK(std::regex_search(svg, std::regex(R"(class="surface-title"[^>]*>1: (wall, facing [+-][xyz]|floor|ceiling))")));
    CHECK(svg.find("<circle") == std::string::npos);  // outlines, not thousands of dots
  }
  const json a = json::parse(test::slurp(gpuOut / "defects.json")), b = json::parse(test::slurp(refOut / "defects.json"));
  REQUIRE(a["defects"].size() == b["defects"].size());
  // The simulated detector's masks are wider than its defects (dilated at its input scale, 1.5 px at 640 px, and
  // blocky from it): the margin the images show is outward, a few pixels at 512 x 288.
  CHECK(a["mask_margin"]["calibrated"] == true);
  CHECK(a["mask_margin"]["px"].get<double>() > 0.3);
  CHECK(a["mask_margin"]["px"].get<double>() < 4);
  REQUIRE(g.defects > 3);
  // The two paths agree up to rounding, not bit for bit: depth_warp's float arithmetic on the device rounds
  // differently from the C++ (Vulkan lets a GPU's division be 2.5 ULP off), so the fused clouds differ by a few
  // points on voxel boundaries, and a point on a mask pixel's edge can be held by a view on one path and not the
  // other. So the defects are the same defects, of the same classes, and their points and measurements agree to
  // within what a few such points move: counts within 0.1 % + 2 points, measurements within 0.5 % (1e-3 where
  // the points agree exactly: then only the kernels' float sums differ).
  const auto near = [](double p, double q, double rel) { return std::abs(p - q) <= rel * std::max(1.0, std::abs(q)); };
  const double pa = a["defect_points"].get<double>(), pb = b["defect_points"].get<double>();
  INFO("defect points: gpu " << pa << ", ref " << pb);
  CHECK(std::abs(pa - pb) <= 1e-3 * pb + 2);
  for (std::size_t i = 0; i < a["defects"].size(); ++i) {
    const auto &x = a["defects"][i], &y = b["defects"][i];
    CHECK(x["class"] == y["class"]);
    const double na = x["points"].get<double>(), nb = y["points"].get<double>();
    INFO("defect " << i << " points: gpu " << na << ", ref " << nb);
    CHECK(std::abs(na - nb) <= 1e-3 * nb + 2);
    for (const auto& [k, v] : x["measurements"].items()) {
      const double p = v["value"].get<double>(), q = y["measurements"][k]["value"].get<double>();
      INFO("defect " << i << " " << k << ": gpu " << p << ", ref " << q);
      CHECK(near(p, q, na == nb ? 1e-3 : 5e-3));
    }
  }
  // Deterministic: a second GPU run writes the same bytes.
  run::runPipeline(config(ds.datasetJson, again, "lavapipe"));
  CHECK(test::slurp(again / "defects.json") == test::slurp(gpuOut / "defects.json"));
  // Resume: the expensive stages are read back, the result is the same.
  auto c = config(ds.datasetJson, gpuOut, "lavapipe");
  c.resume = true;
  const auto resumed = run::runPipeline(c);
  int reused = 0;
  for (const auto& s : resumed.stages) reused += s.resumed;
  CHECK(reused == 4);  // frames, reconstruct, densify, vote
  CHECK(test::slurp(again / "defects.json") == test::slurp(gpuOut / "defects.json"));
  // The thresholds apply to the cached counts; the depth test changes the counts themselves.
  c.vote.tau1 = 0.6;
  const auto stricter = run::runPipeline(c);
  CHECK(stricter.stages[4].name == "vote");
  CHECK(stricter.stages[4].resumed);
  CHECK(stricter.defectPoints < resumed.defectPoints);
  c.vote.depthTolAbs = 12;
  const auto changed = run::runPipeline(c);
  CHECK(changed.stages[4].name == "vote");
  CHECK(!changed.stages[4].resumed);
  CHECK(changed.stages[3].resumed);  // densify
}

TEST_CASE("run with exact masks measures the synthetic defects", "[run][quantify][slow]") {
  const auto ds = test::ciDataset(1280, 720, 256, true);
  const auto out = freshOut("gt-masks");
  run::runPipeline(config(ds.datasetJson, out, "lavapipe"));
  std::string err;
  const fs::path evalJson = out / "eval.json";
  const int rc = test::runDefectmap("eval --gt " + ds.gtJson.string() + " --pred " + (out / "defects.json").string() + " --json",
                                    err, evalJson.string());
  REQUIRE(rc == 0);
  const json e = json::parse(test::slurp(evalJson));
  WARN("exact masks, 1280x720: P " << e["precision"] << " R " << e["recall"] << " F1 " << e["f1"] << ", crack width MAE "
                                   << e["crack_width_mae_mm"] << " mm, length |rel| " << e["crack_length_mean_abs_rel_error"]
                                   << ", areas " << e["area_mean_abs_rel_error"].dump());
  // Every defect is found, one of them (a spalling on the footing) only two views see (vote/few_views.h).
  CHECK(e["recall"].get<double>() >= 0.95);
  // Exact masks: the images confirm them as drawn, so the margin they show is none, to a fraction of a pixel.
  const json margin = json::parse(test::slurp(out / "defects.json"))["mask_margin"];
  WARN("mask margin " << margin.dump());
  CHECK(margin["calibrated"] == true);
  CHECK(std::abs(margin["px"].get<double>()) < 0.5);
  // Exact masks: the region refinement must not move them (region_refine.h keeps a mask on the image's edge; a
  // honeycomb's cut, following its outermost pores, used to replace it 4 % small). 3 %: the spalling beside the
  // footing's corner is 2.2 % low (its footprint, area.cpp's plane check), every other class within 0.2 %.
  for (const auto& [cls, err] : e["area_mean_abs_rel_error"].items()) {
    INFO("class " << cls);
    CHECK(err.get<double>() <= 0.03);
  }
  // The scene's photometry is drawn at random (its crack reflectance too) and the estimator is not told it: at
  // 1280x720 no crack here is wide enough in pixels to show its own contrast, so the widths rest on the
  // configured contrast and its wide interval. What must hold is that interval: the truth inside it, and not
  // so wide that it says nothing. (The accuracy where contrast is measured is in crack_test and the README.)
  CHECK(e["crack_width_mae_mm"].get<double>() <= 0.35);
  const json defects = json::parse(test::slurp(out / "defects.json"));
  std::map<int, json> byId;
  for (const auto& d : defects["defects"]) byId[d["id"].get<int>()] = d;
  int widths = 0, inside = 0;
  for (const auto& m : e["matches"]) {
    if (!m.contains("mean_width_mm")) continue;
    const double w = m["mean_width_mm"][0], truth = m["mean_width_mm"][1];
    const json& d = byId.at(m["id"].get<int>());
    const double u = d["measurements"]["mean_width_mm"]["uncertainty"];
    ++widths;
    inside += std::abs(w - truth) <= u;
    CHECK(u < 2 * std::max(truth, 0.2));
    CHECK(d.contains("width_calibration"));
  }
  CHECK(widths >= 4);
  CHECK(inside >= 0.8 * widths);
}

TEST_CASE("run: a crack's width is measured along its whole trace and not only where its points are", "[run][quantify][slow]") {
  // The simulated detector's masks: the vote keeps a crack's point where half the views that see it detected it,
  // so a crack's points stop short of its thin ends, which its trace (fused over every view) reaches. Its widths
  // are measured in the views of its trace and along it: their cells span the trace from end to end.
  const auto ds = test::ciDataset(1280, 720, 256, false, 6);
  const auto out = freshOut("width-along-trace");
  run::runPipeline(config(ds.datasetJson, out, "ref"));
  const json defects = json::parse(test::slurp(out / "defects.json"));
  int traced = 0;
  for (const auto& d : defects["defects"]) {
    if (d["class_name"] != "crack" || d["length_source"] != "trace" || !d.contains("width_calibration")) continue;
    const auto& along = d["width_calibration"]["width_along"];
    REQUIRE(!along.empty());
    const double span = along.back()[0].get<double>() + 5, ends = d["measurements"]["end_to_end_mm"]["value"].get<double>();
    const double points = d["measurements"]["end_to_end_points_mm"]["value"].get<double>();
    INFO("crack " << d["id"] << ": widths over " << span << " mm, its trace " << ends << " mm end to end, its points " << points);
    CHECK(span >= 0.9 * ends);
    ++traced;
  }
  CHECK(traced >= 3);
}

TEST_CASE("eval aligns a run in another frame (as COLMAP's) to the ground truth by its cameras", "[run][eval][slow]") {
  const auto ds = test::ciDataset(512, 288, 128, false);
  const auto out = freshOut("eval-frame"), moved = freshOut("eval-frame-moved");
  run::runPipeline(config(ds.datasetJson, out, "ref"));
  // The same run in a frame rotated, shifted and scaled by 1.0004 (a metric scale's typical error).
  fs::create_directories(moved);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.3, 1, -0.2).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(1234, -567, 89);
  const double s = 1.0004;
  auto model = io::readColmapModel(out / "sparse");
  for (auto& [id, im] : model.images) {
    const Eigen::Vector3d c = s * (R * im.pose.center()) + t;
    im.pose.R = im.pose.R * R.transpose();
    im.pose.t = -im.pose.R * c;
  }
  io::writeColmapModel(model, moved / "sparse", io::ColmapFormat::Text);
  auto cloud = report::readPly(out / "points.ply");
  for (auto& p : cloud.points) p = (s * (R * p.cast<double>()) + t).cast<float>();
  report::writePly(moved / "points.ply", cloud);
  // defects.json records the hash of its points.ply: a run in the moved frame would have written the moved one.
  json moverDefects = json::parse(test::slurp(out / "defects.json"));
  moverDefects["points_file"]["xxh3_64"] = run::hashFile(moved / "points.ply");
  std::ofstream(moved / "defects.json") << moverDefects.dump(1);
  std::string err;
  REQUIRE(test::runDefectmap("eval --json --gt " + ds.gtJson.string() + " --pred " + (out / "defects.json").string(), err,
                             (out / "eval.json").string()) == 0);
  REQUIRE(test::runDefectmap("eval --json --gt " + ds.gtJson.string() + " --pred " + (moved / "defects.json").string(), err,
                             (moved / "eval.json").string()) == 0);
  const json a = json::parse(test::slurp(out / "eval.json")), b = json::parse(test::slurp(moved / "eval.json"));
  CHECK(!a["alignment"]["applied"].get<bool>());
  CHECK(b["alignment"]["applied"].get<bool>());
  CHECK(std::abs(b["alignment"]["scale"].get<double>() - 1 / s) < 1e-6);
  CHECK(b["alignment"]["rms_mm"].get<double>() < 0.01);
  CHECK(a["true_positives"] == b["true_positives"]);
  CHECK(a["predicted"] == b["predicted"]);
}
