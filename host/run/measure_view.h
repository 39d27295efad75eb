// The quantify stage's unit of work: one defect measured in one view (its region there, the crack or area
// measurement, and for the representative view the report's crop with the outline and figure drawn).
#pragma once
#include <mutex>
#include <optional>
#include <opencv2/core.hpp>
#include <vector>

#include "geom/camera.h"
#include "geom/pose.h"
#include "quantify/crack.h"
#include "quantify/defect_record.h"
#include "quantify/views.h"
#include "scale/align.h"

namespace dm::engine {
class Context;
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
  const cv::Mat* owners = nullptr;    // quantify::ownership of the instances measured in this view
};

struct ViewResult {
  std::optional<quantify::MeasuredView> view;  // nullopt: the defect's points hit no region here
  std::vector<unsigned char> crop;              // JPEG, when asked for
};

// `gpuLock` serializes the kernel calls when several threads measure at once (one Vulkan queue).
// `owner`: the instance's index in the view's ownership map; `voxelMm`: the point spacing.
ViewResult measureInView(engine::Context* ctx, std::mutex& gpuLock, const quantify::InstancePoints& instance, int owner,
                         const quantify::ViewHits& hits, const ViewImage& view, double voxelMm,
                         const quantify::CrackOptions& crackOptions, bool makeCrop);

}  // namespace dm::run
