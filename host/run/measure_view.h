// The quantify stage's unit of work: one defect measured in one view (its region there, the crack or area
// measurement, and for the representative view the report's crop with the outline and figure drawn).
#pragma once
#include <optional>
#include <opencv2/core.hpp>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"
#include "quantify/crack.h"
#include "quantify/defect_record.h"
#include "quantify/mask_margin.h"
#include "quantify/region_refine.h"
#include "quantify/views.h"
#include "scale/align.h"

namespace dm {
class Backend;
}

namespace dm::run {

struct ViewImage {
  int frame = 0;
  std::string image;        // file name, for the record
  const cv::Mat* bgr = nullptr;
  const cv::Mat* mask = nullptr;  // CV_16U class bitmasks at the camera's size
  const scale::AlignedFrame* aligned = nullptr;
  geom::Camera camera;
  geom::Pose pose;
  std::span<const iface::vec2> rays;  // the camera's per-pixel rays
  const cv::Mat* owners = nullptr;    // quantify::ownership of the instances of the class measured in this view
                                      // (null when the instance is the only one)
  const cv::Mat* components = nullptr;  // quantify::classComponents of the instance's class here
};

// An area view's mask margin (mask_margin.h), for the run-level pass that measures the margin and applies it.
struct ViewMargin {
  std::optional<quantify::MarginProfile> profile;  // where the image could not check the mask: its profile
  std::optional<double> offsetPx;  // where it could: the offset that turned the mask into the region the image showed
  double bandMm2 = 0;              // the unchecked mask's boundary uncertainty when no margin is measured: the band a
                                   // model's outline errs by, all round its outline
};

struct ViewResult {
  std::optional<quantify::MeasuredView> view;  // nullopt: the defect's points hit no region here
  std::optional<quantify::CrackMeasurement> crack;  // cracks: the view's profiles, for the fused width
  std::vector<unsigned char> crop;              // JPEG, when asked for
  std::optional<ViewMargin> margin;              // area defects
};

// `owner`: the instance's index in the view's ownership map; `voxelMm`: the point spacing. Several threads may
// measure at once (the backend serializes its kernels).
ViewResult measureInView(Backend& backend, const quantify::InstancePoints& instance, int owner,
                         const quantify::ViewHits& hits, const ViewImage& view, double voxelMm,
                         const quantify::CrackOptions& crackOptions, const quantify::RefineOptions& refine, bool makeCrop);

}  // namespace dm::run
