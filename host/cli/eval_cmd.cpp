// `defectmap eval`: predicted defects (defects.json and the points.ply beside it) against the synthetic
// ground truth (gt.json): paper 000's detection protocol (a prediction matches a GT defect of its class when
// at least 30 % of its points lie on it, each GT defect matched once) and the measurement errors of the
// matched defects by class, then each false positive and each miss with where it is and what it is. A run on
// COLMAP poses is first aligned to the ground truth by its camera centres.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "eval/detection_eval.h"
#include "eval/ground_truth.h"
#include "eval/miss_views.h"
#include "eval/width_split.h"
#include "io/colmap_model.h"
#include "io/format_error.h"
#include "report/ply.h"
#include "quantify/defect_record.h"
#include "quantify/grades.h"
#include "run/stage_cache.h"
#include "core/classes.h"

namespace dm::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json readPrediction(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw io::FormatError(path + ": cannot be opened");
  json pred;
  try {
    pred = json::parse(in);
  } catch (const json::exception& e) {
    throw io::FormatError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (pred.value("format", "") != "defectmap-defects") throw io::FormatError(path + ": not a defectmap defects.json");
  return pred;
}

// The points.ply beside defects.json, refused when it is not the one defects.json was written with: by the hash
// it records, or (older files) by the point count.
report::LabelledCloud readRunCloud(const json& pred, const std::string& predPath) {
  const fs::path plyPath = fs::path(predPath).parent_path() / "points.ply";
  if (pred.contains("points_file") && run::hashFile(plyPath) != pred["points_file"].value("xxh3_64", ""))
    throw io::FormatError(plyPath.string() + ": not the points.ply that " + predPath + " was written with (its hash differs)");
  auto cloud = report::readPly(plyPath);
  if (pred.contains("points") && cloud.points.size() != pred["points"].get<std::size_t>())
    throw io::FormatError(plyPath.string() + ": holds " + std::to_string(cloud.points.size()) + " points, " + predPath +
                          " records " + std::to_string(pred["points"].get<std::size_t>()) + " (from another run?)");
  return cloud;
}

// A run on COLMAP poses lives in COLMAP's frame: bring it into the ground truth's by the similarity that maps
// the run's camera centres (sparse/) onto the true ones (gt_sparse/ beside gt.json). Returns what was done.
json alignToTruth(const fs::path& runDir, const fs::path& gtSparse, report::LabelledCloud& cloud) {
  json alignment = {{"applied", false}};
  if (!fs::exists(runDir / "sparse" / "images.txt") || !fs::exists(gtSparse / "images.txt")) return alignment;
  const auto run = io::readColmapModel(runDir / "sparse"), truth = io::readColmapModel(gtSparse);
  std::map<std::string, Eigen::Vector3d> gtCentre;
  for (const auto& [id, im] : truth.images) gtCentre[im.name] = im.pose.center();
  std::vector<Eigen::Vector3d> a, b;
  for (const auto& [id, im] : run.images)
    if (gtCentre.count(im.name)) a.push_back(im.pose.center()), b.push_back(gtCentre[im.name]);
  if (a.size() < 3) return alignment;
  Eigen::Matrix3Xd A(3, a.size()), B(3, b.size());
  for (std::size_t i = 0; i < a.size(); ++i) A.col(i) = a[i], B.col(i) = b[i];
  const Eigen::Matrix4d T = Eigen::umeyama(A, B, true);
  double before = 0, after = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    before += (A.col(i) - B.col(i)).squaredNorm();
    after += ((T * A.col(i).homogeneous()).head<3>() - B.col(i)).squaredNorm();
  }
  before = std::sqrt(before / a.size());
  after = std::sqrt(after / a.size());
  if (before <= 1.0) return alignment;  // already the ground truth's frame (known poses)
  for (auto& p : cloud.points) p = (T * p.cast<double>().homogeneous()).head<3>().cast<float>();
  return {{"applied", true}, {"cameras", a.size()}, {"scale", std::cbrt(T.topLeftCorner<3, 3>().determinant())}, {"rms_mm", after}};
}

struct Scored {
  eval::DetectionScore score;
  eval::Mistakes mistakes;
};
Scored scoreRun(const json& pred, const report::LabelledCloud& cloud, const eval::GroundTruth& gt, double tol) {
  std::map<int, std::size_t> indexOfId;
  std::vector<eval::PredictedInstance> instances;
  for (const auto& d : pred.at("defects")) {
    indexOfId[d.at("id").get<int>()] = instances.size();
    instances.push_back({d.at("class").get<int>(), {}});
  }
  for (std::size_t i = 0; i < cloud.points.size(); ++i)
    if (cloud.instance[i] >= 0 && indexOfId.count(cloud.instance[i]))
      instances[indexOfId[cloud.instance[i]]].points.push_back(static_cast<std::uint32_t>(i));
  std::vector<int> gtClass;
  for (const auto& d : gt.defects) gtClass.push_back(d.cls);
  const auto near = [&](std::uint32_t p) { return gt.near(cloud.points[p].cast<double>(), tol); };
  Scored r;
  r.score = eval::scoreDetections(instances, gtClass, near);
  r.mistakes = eval::explainMistakes(instances, gtClass, r.score, eval::overlaps(instances, near));
  if (!gt.distractors.empty())
    eval::nameDistractors(r.mistakes, instances, [&](std::uint32_t p) { return gt.distractorAt(cloud.points[p].cast<double>(), tol); });
  return r;
}

// Where a GT defect is: the mean of its outline (or polyline) on its surface, world mm.
Eigen::Vector3d gtCentre(const eval::GroundTruth& gt, int g) {
  const auto& d = gt.defects[g];
  const auto& s = gt.scene.surfaces[d.surface];
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : d.points) c += s.point(p.x(), p.y());
  return d.points.empty() ? c : c / static_cast<double>(d.points.size());
}

// The false positives and the misses, with where they are and what they are; each miss with the frames of the
// scene (beside gt.json) that hold it and those whose detector masks cover it (eval/miss_views.h).
json mistakesJson(const json& pred, const eval::GroundTruth& gt, const eval::Mistakes& m, const fs::path& sceneDir) {
  json fps = json::array(), misses = json::array();
  const auto& defs = pred.at("defects");
  for (const auto& f : m.falsePositives) {
    const auto& d = defs[f.instance];
    json e = {{"id", d.at("id")}, {"class", d.value("class_name", std::string(kClassNames[d.at("class").get<int>()]))},
              {"centroid_mm", d.value("centroid_mm", json::array())}, {"points", d.value("points", 0)}, {"kind", f.kind}};
    if (f.gt >= 0) e["gt"] = f.gt, e["gt_class"] = kClassNames[gt.defects[f.gt].cls];
    if (f.distractor >= 0) {
      const auto& x = gt.distractors.at(f.distractor);
      e["distractor"] = {{"id", x.id}, {"kind", x.kind}};
      if (x.framesSeen >= 0) e["distractor"]["frames_seen"] = x.framesSeen, e["distractor"]["frames_masked"] = x.framesMasked;
    }
    fps.push_back(e);
  }
  // Every GT defect's frames (not only the misses'), for what the views agree on.
  std::vector<int> ids, idClass;
  for (const auto& d : gt.defects) ids.push_back(d.id), idClass.push_back(d.cls);
  const auto views = eval::missViews(sceneDir, ids, idClass);
  for (const auto& x : m.misses) {
    const Eigen::Vector3d c = gtCentre(gt, x.gt);
    json e = {{"gt", x.gt}, {"class", kClassNames[gt.defects[x.gt].cls]}, {"centroid_mm", {c.x(), c.y(), c.z()}}, {"kind", x.kind}};
    if (const auto v = views.find(gt.defects[x.gt].id); v != views.end())
      e["views"] = {{"holding", v->second.holding}, {"detected", v->second.detected}, {"with_class", v->second.withClass}};
    if (x.instance >= 0) e["id"] = defs[x.instance].at("id"), e["pred_class"] = kClassNames[defs[x.instance].at("class").get<int>()];
    misses.push_back(e);
  }
  json out = {{"false_positives", fps}, {"misses", misses}};
  if (!views.empty()) {
    std::vector<bool> missedGt(gt.defects.size(), false);
    for (const auto& x : m.misses) missedGt[x.gt] = true;
    int agreed = 0, kept = 0;
    for (std::size_t g = 0; g < gt.defects.size(); ++g) {
      const auto v = views.find(gt.defects[g].id);
      if (v == views.end() || !eval::viewsAgree(v->second)) continue;
      ++agreed;
      kept += !missedGt[g];
    }
    out["views_agree"] = {{"defects", agreed}, {"kept", kept}, {"kept_share", agreed ? json(double(kept) / agreed) : json(nullptr)}};
  }
  return out;
}

void printMistakes(const json& mj) {
  auto where = [](const json& c) {
    char b[96];
    // Rounded, + 0.0: no "-0".
    std::snprintf(b, sizeof b, "(%.0f, %.0f, %.0f) mm", std::round(c[0].get<double>()) + 0.0, std::round(c[1].get<double>()) + 0.0, std::round(c[2].get<double>()) + 0.0);
    return std::string(b);
  };
  for (const auto& f : mj["false_positives"]) {
    std::string on;
    if (f.contains("gt")) on = " (on GT " + std::to_string(f["gt"].get<int>()) + ", " + f["gt_class"].get<std::string>() + ")";
    if (f.contains("distractor")) {
      const auto& x = f["distractor"];
      on = " (" + x["kind"].get<std::string>() + " " + std::to_string(x["id"].get<int>());
      if (x.contains("frames_seen"))
        on += ", masked in " + std::to_string(x["frames_masked"].get<int>()) + " of the " + std::to_string(x["frames_seen"].get<int>()) +
              " frames that see it";
      on += ")";
    }
    std::printf("false positive #%d %s at %s, %d points: %s%s\n", f["id"].get<int>(), f["class"].get<std::string>().c_str(),
                where(f["centroid_mm"]).c_str(), f["points"].get<int>(), f["kind"].get<std::string>().c_str(), on.c_str());
  }
  for (const auto& x : mj["misses"]) {
    std::string views;
    if (x.contains("views")) {
      const auto& v = x["views"];
      views = "; the masks cover it in " + std::to_string(v["detected"].get<int>()) + " of the " +
              std::to_string(v["holding"].get<int>()) + " frames that hold it (" + std::to_string(v["with_class"].get<int>()) +
              " with its class)";
    }
    std::printf("miss: GT %d %s at %s: %s%s%s\n", x["gt"].get<int>(), x["class"].get<std::string>().c_str(), where(x["centroid_mm"]).c_str(),
                x["kind"].get<std::string>().c_str(),
                x.contains("id") ? (" (#" + std::to_string(x["id"].get<int>()) + ", " + x["pred_class"].get<std::string>() + ")").c_str() : "",
                views.c_str());
  }
}

// Measurement errors of the matched defects.
struct Errors {
  std::vector<double> width, length;  // mm; relative
  std::vector<double> widthSigned;    // mm
  int widthInside = 0;                // the truth inside the stated 95 % interval
  struct Split {
    std::string source;  // where the width's contrast came from (defects.json width_calibration)
    eval::WidthSplit split;
    double ratio = 0;    // estimate / truth
  };
  std::vector<Split> widthSplits;     // the matched cracks whose truth carries its interior reflectance
  std::vector<double> lengthClosed;   // relative, cracks with no open end (both ends seen)
  struct GradeCount {
    int graded = 0, right = 0, borderline = 0;
  };
  std::map<std::string, GradeCount> grades;  // per standard
  std::map<int, std::vector<double>> area;  // per class, relative
  std::map<int, std::vector<double>> areaClosed;  // per class, relative, those with their outline seen (area_open_share)
  json matches = json::array();
};
// A matched crack's grades against the grades of its truth, under the built-in tables of the same id (a standard
// not built in is skipped): right when the grade is the truth's, or when it is borderline and the truth lies
// inside the measurement's interval (issue 15: an interval that reaches the neighbouring grade says so).
json gradeChecks(const json& d, const synth::Defect& truth, std::map<std::string, Errors::GradeCount>& counts) {
  json out = json::array();
  for (const auto& g : d.at("grades")) {
    const std::string id = g.value("standard", "");
    const auto& tables = quantify::builtinGrades();
    const auto table = std::find_if(tables.begin(), tables.end(), [&](const auto& t) { return t.id == id; });
    if (table == tables.end()) continue;
    const double t = table->measure == "max_width_mm"    ? truth.maxWidth
                     : table->measure == "mean_width_mm" ? truth.meanWidth
                     : table->measure == "length_mm"     ? truth.length
                                                         : NAN;
    const auto& m = d.at("measurements");
    if (!std::isfinite(t) || !m.contains(table->measure)) continue;
    const double v = m[table->measure].value("value", 0.0), u = m[table->measure].value("uncertainty", 0.0);
    const std::string truthGrade = quantify::grade(*table, t, 0).grade;
    const bool borderline = g.value("borderline", false);
    const bool right = borderline ? std::abs(v - t) <= u : g.value("grade", "") == truthGrade;
    auto& c = counts[id];
    ++c.graded, c.right += right, c.borderline += borderline;
    out.push_back({{"standard", id}, {"grade", g.value("grade", "")}, {"truth_grade", truthGrade}, {"borderline", borderline}, {"right", right}});
  }
  return out;
}

Errors measurementErrors(const json& pred, const eval::GroundTruth& gt, const eval::DetectionScore& score) {
  Errors r;
  std::size_t k = 0;
  for (const auto& d : pred.at("defects")) {
    const int g = score.matchOf[k++];
    if (g < 0) continue;
    const auto& truth = gt.defects[g];
    const auto& m = d.at("measurements");
    json e = {{"id", d.at("id")}, {"gt", g}, {"class", kClassNames[truth.cls]}};
    if (truth.isCrack()) {
      if (m.contains("mean_width_mm")) {
        const double w = m["mean_width_mm"]["value"].get<double>(), u = m["mean_width_mm"].value("uncertainty", 0.0);
        r.width.push_back(std::abs(w - truth.meanWidth));
        r.widthSigned.push_back(w - truth.meanWidth);
        r.widthInside += std::abs(w - truth.meanWidth) <= u;
        e["mean_width_mm"] = {w, truth.meanWidth};
        e["mean_width_uncertainty_mm"] = u;
        if (d.contains("width_calibration") && d["width_calibration"].contains("interior_reflectance"))
          if (const auto sp = eval::splitWidth(truth, w, d["width_calibration"]["interior_reflectance"].get<double>())) {
            const std::string source = d["width_calibration"].value("contrast_source", "");
            r.widthSplits.push_back({source, *sp, w / truth.meanWidth});
            e["width_split"] = {{"contrast_source", source},        {"contrast_used", sp->contrastUsed},
                                {"contrast_truth", sp->contrastTruth}, {"deficit_ratio", sp->deficitRatio},
                                {"contrast_ratio", sp->contrastRatio}};
          }
      }
      if (m.contains("length_mm")) {
        const double l = m["length_mm"]["value"].get<double>();
        const int open = d.value("length_open_ends", 0);
        r.length.push_back((l - truth.length) / truth.length);
        if (open == 0) r.lengthClosed.push_back(r.length.back());
        e["length_mm"] = {l, truth.length};
        e["length_open_ends"] = open;
      }
      if (d.contains("grades")) e["grades"] = gradeChecks(d, truth, r.grades);
    } else if (m.contains("area_mm2")) {
      const double a = m["area_mm2"]["value"].get<double>();
      const double open = d.value("area_open_share", 0.0);
      r.area[truth.cls].push_back((a - truth.area) / truth.area);
      if (open < quantify::kAreaOpenShare) r.areaClosed[truth.cls].push_back(r.area[truth.cls].back());
      e["area_mm2"] = {a, truth.area};
      e["area_open_share"] = open;
    }
    r.matches.push_back(e);
  }
  return r;
}

double mean(const std::vector<double>& v, bool absolute) {
  double s = 0;
  for (double x : v) s += absolute ? std::abs(x) : x;
  return v.empty() ? 0.0 : s / v.size();
}

double medianOf(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The medians of the matched cracks' width splits (eval/width_split.h), over all of them and per contrast source.
json splitSummary(const std::vector<Errors::Split>& splits) {
  auto summary = [](const std::vector<const Errors::Split*>& ss) {
    std::vector<double> r, d, c;
    for (const auto* s : ss) r.push_back(s->ratio), d.push_back(s->split.deficitRatio), c.push_back(s->split.contrastRatio);
    return json{{"cracks", ss.size()}, {"ratio_median", medianOf(r)}, {"deficit_ratio_median", medianOf(d)}, {"contrast_ratio_median", medianOf(c)}};
  };
  std::vector<const Errors::Split*> all;
  std::map<std::string, std::vector<const Errors::Split*>> bySource;
  for (const auto& s : splits) all.push_back(&s), bySource[s.source].push_back(&s);
  json out = summary(all);
  out["by_contrast_source"] = json::object();
  for (const auto& [src, ss] : bySource) out["by_contrast_source"][src] = summary(ss);
  return out;
}

json figures(const eval::DetectionScore& score, const Errors& err, const json& alignment) {
  json out = {{"ground_truth", score.groundTruth},
              {"predicted", score.predicted},
              {"true_positives", score.truePositives},
              {"precision", score.precision()},
              {"recall", score.recall()},
              {"f1", score.f1()},
              {"crack_width_mae_mm", mean(err.width, true)},
              {"crack_width_bias_mm", mean(err.widthSigned, false)},
              {"crack_width_inside_interval", err.width.empty() ? 0.0 : double(err.widthInside) / err.width.size()},
              {"crack_length_mean_abs_rel_error", mean(err.length, true)},
              {"crack_length_mean_rel_error", mean(err.length, false)},
              {"crack_length_closed_mean_abs_rel_error", mean(err.lengthClosed, true)},
              {"matched_cracks_closed", err.lengthClosed.size()},
              {"matched_cracks", err.width.size()},
              {"crack_width_split", splitSummary(err.widthSplits)},
              {"alignment", alignment},
              {"matches", err.matches}};
  for (const auto& [c, v] : err.area) {
    out["area_mean_abs_rel_error"][std::string(kClassNames[c])] = mean(v, true);
    const auto closed = err.areaClosed.find(c);
    out["area_closed_mean_abs_rel_error"][std::string(kClassNames[c])] =
        closed == err.areaClosed.end() ? json(nullptr) : json(mean(closed->second, true));
  }
  out["grades"] = json::object();
  for (const auto& [id, g] : err.grades) out["grades"][id] = {{"graded", g.graded}, {"right", g.right}, {"borderline", g.borderline}};
  return out;
}

void printFigures(const eval::DetectionScore& score, const Errors& err, const json& alignment) {
  if (alignment["applied"].get<bool>())
    std::printf("aligned to the ground truth by %zu camera centres: scale %.5f, %.2f mm RMS\n",
                alignment["cameras"].get<std::size_t>(), alignment["scale"].get<double>(), alignment["rms_mm"].get<double>());
  std::printf("detection: %d ground truth, %d predicted, %d matched: precision %.3f recall %.3f F1 %.3f\n",
              score.groundTruth, score.predicted, score.truePositives, score.precision(), score.recall(), score.f1());
  std::printf("cracks (%zu matched): mean width MAE %.3f mm (bias %+.3f mm, truth inside the 95 %% interval for %d), length error %.1f %% "
              "(mean |relative|; %.1f %% over the %zu with both ends seen)\n",
              err.width.size(), mean(err.width, true), mean(err.widthSigned, false), err.widthInside, 100 * mean(err.length, true),
              100 * mean(err.lengthClosed, true), err.lengthClosed.size());
  if (!err.widthSplits.empty()) {
    const json sp = splitSummary(err.widthSplits);
    std::printf("crack widths, estimate / truth (medians over %zu): %.3f, the deficit measured %.3f of the truth's and the "
                "truth's contrast %.3f of the one used",
                err.widthSplits.size(), sp["ratio_median"].get<double>(), sp["deficit_ratio_median"].get<double>(),
                sp["contrast_ratio_median"].get<double>());
    for (const auto& [src, v] : sp["by_contrast_source"].items())
      std::printf("; contrast from %s (%zu): %.3f, %.3f", src.empty() ? "unknown" : src.c_str(), v["cracks"].get<std::size_t>(),
                  v["deficit_ratio_median"].get<double>(), v["contrast_ratio_median"].get<double>());
    std::printf("\n");
  }
  for (const auto& [id, g] : err.grades)
    std::printf("grades %s: %d of %d right (%d borderline, right only with the truth inside the interval)\n", id.c_str(), g.right,
                g.graded, g.borderline);
  for (const auto& [c, v] : err.area) {
    const auto closed = err.areaClosed.find(c);
    const std::size_t n = closed == err.areaClosed.end() ? 0 : closed->second.size();
    char seen[96] = "";
    if (n < v.size()) std::snprintf(seen, sizeof seen, "; %.1f %% over the %zu with their outline seen", n ? 100 * mean(closed->second, true) : 0.0, n);
    std::printf("%s (%zu matched): area error %.1f %% (mean |relative|%s)\n", std::string(kClassNames[c]).c_str(), v.size(),
                100 * mean(v, true), seen);
  }
}

}  // namespace

Handler addEval(CLI::App& app) {
  auto* cmd = app.add_subcommand("eval", "Score defects.json against a synthetic scene's gt.json (precision, recall, F1, measurement errors)");
  cmd->footer("Example:\n  defectmap eval --gt demo/scene/gt.json --pred demo/run/defects.json --json");
  auto gtPath = std::make_shared<std::string>(), predPath = std::make_shared<std::string>();
  auto asJson = std::make_shared<bool>(false);
  auto tol = std::make_shared<double>(6.0);
  cmd->add_option("--gt", *gtPath, "gt.json of a defectmap synth scene")->required();
  cmd->add_option("--pred", *predPath, "defects.json of a run (its points.ply must be beside it)")->required();
  cmd->add_option("--tolerance", *tol, "a point lies on a GT defect within this distance of its geometry (mm)")->capture_default_str();
  cmd->add_flag("--json", *asJson, "print the figures as JSON");
  return [=] {
    const auto gt = eval::readGroundTruth(*gtPath);
    const json pred = readPrediction(*predPath);
    auto cloud = readRunCloud(pred, *predPath);
    const json alignment = alignToTruth(fs::path(*predPath).parent_path(), fs::path(*gtPath).parent_path() / "gt_sparse", cloud);
    const Scored scored = scoreRun(pred, cloud, gt, *tol);
    const Errors err = measurementErrors(pred, gt, scored.score);
    const json mistakes = mistakesJson(pred, gt, scored.mistakes, fs::path(*gtPath).parent_path());
    if (*asJson) {
      json out = figures(scored.score, err, alignment);
      if (gt.proxy)
        out["simulator_proxy"] = {{"recall_with_voting", gt.proxy->recallWithVoting},
                                  {"precision_with_voting", gt.proxy->precisionWithVoting},
                                  {"recall_share", gt.proxy->recallWithVoting > 0 ? json(scored.score.recall() / gt.proxy->recallWithVoting) : json(nullptr)}};
      out.update(mistakes);
      std::printf("%s\n", out.dump(1).c_str());
    } else {
      printFigures(scored.score, err, alignment);
      if (gt.proxy && gt.proxy->recallWithVoting > 0)
        std::printf("the simulator's defect-level proxy with voting: recall %.3f, precision %.3f (random false positives left out); "
                    "this run's recall is %.0f %% of it\n",
                    gt.proxy->recallWithVoting, gt.proxy->precisionWithVoting, 100 * scored.score.recall() / gt.proxy->recallWithVoting);
      if (mistakes.contains("views_agree")) {
        const auto& a = mistakes["views_agree"];
        std::printf("views' agreement: %d of the %d defects are masked with their class in two frames or more and in half the "
                    "frames that hold them or more: a vote that needs two views to agree should keep these; this run keeps %d of them\n",
                    a["defects"].get<int>(), scored.score.groundTruth, a["kept"].get<int>());
      }
      printMistakes(mistakes);
    }
    return 0;
  };
}

}  // namespace dm::cli
