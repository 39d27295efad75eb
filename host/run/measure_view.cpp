#include "measure_view.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "quantify/area.h"
#include "core/classes.h"

namespace dm::run {

namespace {

// The representative image: a crop with the region's outline and the figure.
std::vector<unsigned char> crop(const cv::Mat& bgr, const quantify::Region& region, int cls, const std::string& label) {
  const int pad = 40;
  cv::Rect box = region.box;
  box.x -= pad, box.y -= pad, box.width += 2 * pad, box.height += 2 * pad;
  box &= cv::Rect(0, 0, bgr.cols, bgr.rows);
  cv::Mat c = bgr(box).clone();
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(region.mask(box).clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  const auto col = classColour(cls);
  cv::drawContours(c, contours, -1, cv::Scalar(col[2], col[1], col[0]), 1, cv::LINE_AA);
  const double s = std::min(1.0, 320.0 / std::max(c.cols, c.rows));
  if (s < 1) cv::resize(c, c, cv::Size(), s, s, cv::INTER_AREA);
  cv::putText(c, label, {4, c.rows - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(c, label, {4, c.rows - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", c, jpeg, {cv::IMWRITE_JPEG_QUALITY, 85});
  return jpeg;
}

}  // namespace

ViewResult measureInView(Backend& backend, const quantify::InstancePoints& instance, int owner,
                         const quantify::ViewHits& h, const ViewImage& v, double voxelMm,
                         const quantify::CrackOptions& crackOptions, bool makeCrop) {
  ViewResult out;
  const geom::Camera& cam = v.camera;
  const cv::Mat& bgr = *v.bgr;
  const auto& al = *v.aligned;
  // Cracks: also within three point spacings of their points, in pixels at their distance.
  const int nearPx = !isLineClass(instance.cls) ? 0
                                       : std::max(4, static_cast<int>(std::ceil(3 * voxelMm * cam.fx / std::max(1.0, h.distanceMm))));
  const auto region = quantify::regionOf(instance, cam, v.pose, *v.mask, 0.05, v.owners, owner, nearPx,
                                          v.components ? *v.components : cv::Mat());
  if (region.pixels == 0) return out;
  quantify::MeasuredView mv;
  mv.frame = v.frame;
  mv.image = v.image;
  mv.hits = h.hits;
  mv.distanceMm = h.distanceMm;
  mv.box = region.box;
  mv.regionPixels = region.pixels;
  mv.regionComponents = region.components;
  mv.truncated = region.box.x <= 1 || region.box.y <= 1 || region.box.x + region.box.width >= cam.width - 1 ||
                 region.box.y + region.box.height >= cam.height - 1;
  std::string label;
  char b[96];
  if (isLineClass(instance.cls)) {
    // The class's other pixels: other cracks, whose crossings a profile must not measure as this one.
    cv::Mat others = cv::Mat::zeros(region.mask.size(), CV_8U);
    const std::uint16_t bit = static_cast<std::uint16_t>(1u << instance.cls);
    for (int y = 0; y < others.rows; ++y) {
      const std::uint16_t* mk = v.mask->ptr<std::uint16_t>(y);
      const uchar* r = region.mask.ptr<uchar>(y);
      uchar* o = others.ptr<uchar>(y);
      for (int x = 0; x < others.cols; ++x) o[x] = (mk[x] & bit) && !r[x] ? 255 : 0;
    }
    auto m = quantify::measureCrack(region.mask, bgr, cam, al.depth, al.sx, al.sy, crackOptions, v.rays, others);
    mv.values = quantify::crackValues(m);
    std::snprintf(b, sizeof b, "L %.0f mm", m.length.value);
    out.crack = std::move(m);
  } else {
    const auto m = quantify::measureArea(backend, region.mask, cam, al.depth, al.sx, al.sy, al.area);
    mv.values = quantify::areaValues(m);
    std::snprintf(b, sizeof b, "A %.0f mm2", m.area.value);
  }
  label = b;
  if (makeCrop) out.crop = crop(bgr, region, instance.cls, label);
  out.view = std::move(mv);
  return out;
}

}  // namespace dm::run
