// A simulated segmentation model (a YOLO-seg stand-in), so every later stage can be tested against known
// truth. Per image and per ground-truth defect visible in it, detection is decided with a probability that
// falls with apparent size, viewing angle and partial visibility; a fraction of defects is missed in every
// view (a model's systematic blind spots, paper 000: recall 0.76 before voting). A detected mask is the
// rendered defect region at the model's input scale, dilated and jittered (YOLO masks are wider than a thin
// crack and coarse), and its class is swapped by a confusion table. False positives fire on stains,
// formwork joints and tie holes (per view, so multi-view voting can reject them) and at random.
#pragma once
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <map>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"
#include "render.h"

namespace dm::synth {

struct DetectorOptions {
  int inputSize = 640;           // the model's input width (px); masks are made at this scale
  double systematicMiss = 0.15;  // fraction of defects the model never detects
  double detectProb = 0.92;      // per-view probability for a large, frontal, fully visible defect
  double sizeHalfPx = 10;        // apparent size at the model's scale with half the probability
  double angleExponent = 1.0;    // probability *= cos(view angle)^angleExponent
  double minVisible = 0.25;      // visible fraction below which a defect is not detected
  double dilatePx = 1.5;         // mask dilation radius at the model's scale
  double jitterPx = 0.8;         // boundary jitter at the model's scale
  double confusion = 0.12;       // probability of reporting a confusable class instead
  double distractorRate = 0.15;  // per-view probability of firing on a visible stain, joint or tie hole
  double randomFpPerImage = 0.3;
};

struct Detection {
  int cls = 0;
  double confidence = 0;
  std::vector<std::vector<cv::Point2f>> polygons;  // full-resolution pixel coordinates
  int truth = -1;  // the GT defect it came from, -1 for a false positive (kept out of the written files)
};

// What one image's simulation saw, for the defect-level statistics below.
struct DetectionLog {
  std::vector<int> observed, detected;  // GT defect ids visible enough to be detectable / detected
  std::vector<int> distractorsSeen, distractorsFired;
  int randomFalsePositives = 0;
};

std::vector<Detection> simulateDetections(const World& world, const geom::Camera& cam, const geom::Pose& pose,
                                          const RgbFrame& frame, const DetectorOptions& options, std::uint64_t seed,
                                          int frameIndex, DetectionLog* log = nullptr);

// Defect-level precision and recall the simulated detections imply, from the simulator's own bookkeeping
// (which GT defect, distractor or random false positive each mask came from). A proxy of paper 000's
// evaluation until the voting and clustering stages measure it: without voting every GT defect detected in
// some view, every distractor fired in some view and every random false positive is one predicted defect;
// with voting a defect or distractor survives when it is detected in at least `tau` of the views that
// observe it, and a random false positive does not (it is one view among the several that see its place).
struct DetectorStats {
  int groundTruth = 0;
  int detectedAnywhere = 0, distractorClusters = 0, randomFalsePositives = 0;
  int survivingTruth = 0, survivingDistractors = 0;
  double precisionNoVote = 0, recallNoVote = 0, precisionVote = 0, recallVote = 0;
  std::map<int, std::pair<int, int>> distractorFrames;  // distractor id -> (frames that see it, frames it was masked in)
};
DetectorStats detectorStats(int groundTruth, const std::vector<DetectionLog>& logs, double tau = 0.5);

// ultralytics `save_txt` + `save_conf` lines: "cls x1 y1 ... xn yn conf", coordinates normalized to [0, 1]
// as ultralytics does it: the OpenCV pixel coordinate divided by the image width or height.
std::string toYoloSeg(const std::vector<Detection>& detections, int width, int height);
// A class-index label map: 0 background, class + 1 inside a detection (later detections drawn on top).
cv::Mat toLabelMap(const std::vector<Detection>& detections, int width, int height);

}  // namespace dm::synth
