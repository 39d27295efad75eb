// Paper 000's effect on the synthetic abutment: projecting every detection into 3D gives many false defects;
// two-stage voting removes most of them at comparable recall. End to end over the stages built so far:
// rendered frames and simulated detector masks (synth), depth aligned to RGB from the ToF-like depth (scale),
// voting with depth-test visibility (vote, GPU), direction-aware clustering (cluster), and matching to the
// ground truth (eval). Points: the inspected surfaces sampled every 2.5 mm, standing in for a densified cloud.
#include <catch2/catch_test_macros.hpp>
#include <opencv2/imgproc.hpp>

#include "cluster/instances.h"
#include "eval/detection_eval.h"
#include "scale/align.h"
#include "support/ci_world.h"
#include "support/gpu.h"
#include "synth/detector.h"
#include "synth/render.h"
#include "synth/synth.h"
#include "synth/trajectory.h"
#include "vote/vote.h"

using namespace dm;
using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

struct Scored {
  eval::DetectionScore score;
  int defectPoints = 0;
};

Scored clusterAndScore(const std::vector<Eigen::Vector3f>& pts, const std::vector<int>& cls,
                       const std::vector<int>& surf, const std::vector<Vector2d>& st, const synth::World& world) {
  cluster::ClusterOptions co;
  co.eps = 7.5;  // 3 x the sample spacing
  const auto clusters = cluster::clusterDefects(pts, cls, co);
  std::vector<eval::PredictedInstance> pred;
  for (const auto& inst : clusters.instances) pred.push_back({inst.cls, inst.points});
  std::vector<int> gtClass;
  for (const auto& d : world.defects) gtClass.push_back(d.cls);
  auto near = [&](std::uint32_t p) {
    std::vector<int> out;
    for (int id : world.index.near(surf[p], st[p].x(), st[p].y()))
      if (world.defects[id].contains(st[p]) || world.defects[id].edgeDistance(st[p]) < 6.0) out.push_back(id);
    return out;
  };
  Scored s{eval::scoreDetections(pred, gtClass, near), 0};
  for (int c : cls) s.defectPoints += c >= 0;
  return s;
}

}  // namespace

TEST_CASE("voting raises defect-level precision on the synthetic abutment at comparable recall",
          "[vote][synth][slow]") {
  synth::SynthOptions so;
  so.preset = "abutment";
  so.seed = 2;
  so.rgbWidth = 960;
  so.rgbHeight = 540;
  so.depthWidth = 512;
  so.depthHeight = 512;
  so.rgbSamples = 4;
  so = synth::withPresetDefaults(so);
  std::mt19937_64 rng(so.seed * 0x2545F4914F6CDD1Dull + 1);  // as generateDataset draws them
  synth::Scene scene = synth::makeScene(so.preset);
  auto defects = synth::generateDefects(scene, synth::defaultPlan(so.preset), rng);
  const auto poses = synth::makeTrajectory(scene, so.trajectory, rng);
  const synth::World world(std::move(scene), std::move(defects), so.seed);
  const synth::Sensor sensor = synth::makeSensor(so);
  const auto rgbRays = synth::makeRayTable(sensor.rgb, 1);
  const auto depthRays = synth::makeRayTable(sensor.depth, 2);
  scale::Aligner aligner(test::gpuBackend(), sensor.depth, sensor.rgb, sensor.depthToRgb, 1.0);

  std::vector<std::vector<std::uint16_t>> masks(poses.size());
  std::vector<std::vector<float>> depths(poses.size());
  std::vector<vote::View> views;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const auto frame = synth::renderRgb(world, sensor, rgbRays, poses[k], 1.0, k);
    const cv::Mat depth = synth::renderDepth(world, sensor, depthRays, poses[k], 1000 + k);
    depths[k] = aligner.align(std::span<const std::uint16_t>(depth.ptr<std::uint16_t>(), depth.total())).depth;
    cv::Mat bits = cv::Mat::zeros(sensor.rgb.height, sensor.rgb.width, CV_16U);
    for (const auto& det :
         synth::simulateDetections(world, sensor.rgb, poses[k], frame, so.detector, so.seed, static_cast<int>(k))) {
      cv::Mat one = cv::Mat::zeros(bits.size(), CV_8U);
      std::vector<std::vector<cv::Point>> polys;
      for (const auto& poly : det.polygons) {
        polys.emplace_back();
        for (const auto& p : poly)
          polys.back().emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
      }
      cv::fillPoly(one, polys, 255);
      cv::Mat add(bits.size(), CV_16U, cv::Scalar(1u << det.cls));
      cv::bitwise_or(bits, add, bits, one);
    }
    masks[k].assign(bits.ptr<std::uint16_t>(), bits.ptr<std::uint16_t>() + bits.total());
    views.push_back(test::voteView(sensor, poses[k], static_cast<std::uint32_t>(k), masks[k], depths[k]));
  }
  // Points on the inspected surfaces every 2.5 mm.
  std::vector<iface::vec4> points;
  std::vector<Eigen::Vector3f> pts;
  std::vector<int> surf;
  std::vector<Vector2d> st;
  for (const auto& band : world.scene.inspected)
    for (double t = band.t0; t < band.t1; t += 2.5)
      for (double s = band.s0; s < band.s1; s += 2.5) {
        const Vector3d p = world.scene.surfaces[band.surface].point(s, t);
        points.push_back({float(p.x()), float(p.y()), float(p.z()), 1});
        pts.emplace_back(p.cast<float>());
        surf.push_back(band.surface);
        st.emplace_back(s, t);
      }
  const auto votes = vote::countVotes(test::gpuBackend(), points, {}, {}, views, {});
  // Without voting: every point some mask covered, with its most frequent class.
  std::vector<int> anyClass(points.size(), -1);
  for (std::size_t i = 0; i < votes.size(); ++i) {
    if (votes[i].anyDefect == 0) continue;
    int best = 0;
    for (int c = 1; c < 9; ++c)
      if (votes[i].perClass[c] > votes[i].perClass[best]) best = c;
    anyClass[i] = best;
  }
  const auto labels = vote::twoStage(votes, 0.5, 0.5);
  const Scored without = clusterAndScore(pts, anyClass, surf, st, world);
  const Scored with = clusterAndScore(pts, labels.cls, surf, st, world);
  INFO(points.size() << " points, " << poses.size() << " views, " << world.defects.size() << " GT defects");
  INFO("without voting: " << without.defectPoints << " defect points, " << without.score.predicted
                          << " instances, precision " << without.score.precision() << " recall "
                          << without.score.recall() << " F1 " << without.score.f1());
  INFO("with voting:    " << with.defectPoints << " defect points, " << with.score.predicted << " instances, precision "
                          << with.score.precision() << " recall " << with.score.recall() << " F1 " << with.score.f1());
  CHECK(with.score.precision() >= without.score.precision() + 0.2);
  CHECK(with.score.recall() >= without.score.recall() - 0.15);
  CHECK(with.score.f1() > without.score.f1());
  // When written (seed 2, 960x540, 60 views): without voting P 0.40 R 0.74 F1 0.52; with voting P 0.83 R 0.71
  // F1 0.76. Paper 000 on the real abutment: 0.43/0.76/0.56 and 0.89/0.70/0.78.
  WARN("abutment seed 2 at 960x540: without voting P " << without.score.precision() << " R " << without.score.recall()
                                                       << "; with voting P " << with.score.precision() << " R "
                                                       << with.score.recall());
}
