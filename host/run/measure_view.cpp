#include "measure_view.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "quantify/area.h"
#include "quantify/mask_components.h"
#include "core/classes.h"

namespace dm::run {

namespace {

// A round length for a scale bar about a quarter of `spanMm`: 1, 2 or 5 times a power of ten.
double roundBar(double spanMm) {
  const double target = 0.25 * spanMm, p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

// The representative image: a crop around the region, enlarged to a readable size (the longer side about 560
// px, at most 4x), the region's outline, and a scale bar at the view's footprint there (`mmPerPx`: surface mm
// per image pixel at the defect; no bar when unknown), and for a crack the centre line its profiles were measured
// on (`centreLine`, image px: one dot per profile). The view's other detections in the crop (`classes`: its class
// raster; those not touching this defect's region) are outlined thin and grey, so a neighbouring crack in the
// picture is not taken for this one. No figure is burned in: the report's captions give the fused
// figures, which a single view's would contradict.
std::vector<unsigned char> crop(const cv::Mat& bgr, const quantify::Region& region, int cls, double mmPerPx,
                                const std::vector<cv::Point2d>& centreLine, const cv::Mat& classes) {
  const int pad = 40;
  cv::Rect box = region.box;
  box.x -= pad, box.y -= pad, box.width += 2 * pad, box.height += 2 * pad;
  box &= cv::Rect(0, 0, bgr.cols, bgr.rows);
  const double s = std::min(4.0, 560.0 / std::max(box.width, box.height));
  cv::Mat c;
  cv::resize(bgr(box), c, cv::Size(), s, s, s < 1 ? cv::INTER_AREA : cv::INTER_CUBIC);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(region.mask(box).clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  auto toCrop = [&](std::vector<std::vector<cv::Point>>& cs) {
    for (auto& ct : cs)
      for (auto& q : ct) q = cv::Point(static_cast<int>(std::lround((q.x + 0.5) * s - 0.5)), static_cast<int>(std::lround((q.y + 0.5) * s - 0.5)));
  };
  toCrop(contours);
  if (!classes.empty()) {
    // The detections in the crop that do not touch this defect's region (its own mask, wider than a refined
    // region, is not another one).
    const cv::Mat detected = classes(box) != 0;
    cv::Mat other = detected & ~quantify::componentsTouching(detected, region.mask(box));
    std::vector<std::vector<cv::Point>> others;
    cv::findContours(other, others, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    toCrop(others);
    cv::drawContours(c, others, -1, cv::Scalar(170, 170, 170), 1, cv::LINE_AA);
  }
  const auto col = classColour(cls);
  cv::drawContours(c, contours, -1, cv::Scalar(col[2], col[1], col[0]), s >= 2 ? 2 : 1, cv::LINE_AA);
  for (const auto& q : centreLine) {
    const cv::Point p(static_cast<int>(std::lround((q.x - box.x + 0.5) * s - 0.5)), static_cast<int>(std::lround((q.y - box.y + 0.5) * s - 0.5)));
    if (p.x >= 0 && p.y >= 0 && p.x < c.cols && p.y < c.rows) cv::circle(c, p, s >= 2 ? 2 : 1, cv::Scalar(255, 255, 0), cv::FILLED, cv::LINE_AA);
  }
  if (mmPerPx > 0 && std::isfinite(mmPerPx)) {
    const double mmPerCropPx = mmPerPx / s, bar = roundBar(c.cols * mmPerCropPx);
    const int len = static_cast<int>(std::lround(bar / mmPerCropPx)), x0 = 10, y0 = c.rows - 12;
    char t[32];
    std::snprintf(t, sizeof t, bar >= 1 ? "%.0f mm" : "%.1f mm", bar);
    cv::rectangle(c, {x0 - 1, y0 - 5}, {x0 + len + 1, y0 + 1}, cv::Scalar(0, 0, 0), cv::FILLED);
    cv::rectangle(c, {x0, y0 - 4}, {x0 + len, y0}, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::putText(c, t, {x0, y0 - 9}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(c, t, {x0, y0 - 9}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", c, jpeg, {cv::IMWRITE_JPEG_QUALITY, 88});
  return jpeg;
}

}  // namespace

ViewResult measureInView(Backend& backend, const quantify::InstancePoints& instance, int owner,
                         const quantify::ViewHits& h, const ViewImage& v, double voxelMm,
                         const quantify::CrackOptions& crackOptions, const quantify::RefineOptions& refine, bool makeCrop) {
  ViewResult out;
  const geom::Camera& cam = v.camera;
  const cv::Mat& bgr = *v.bgr;
  const auto& al = *v.aligned;
  // Cracks: also within three point spacings of their points, in pixels at their distance.
  const int nearPx = !isLineClass(instance.cls) ? 0
                                       : std::max(4, static_cast<int>(std::ceil(3 * voxelMm * cam.fx / std::max(1.0, h.distanceMm))));
  auto region = quantify::regionOf(instance, cam, v.pose, *v.mask, 0.05, v.owners, owner, nearPx,
                                          v.components ? *v.components : cv::Mat());
  if (region.pixels == 0) return out;
  quantify::MeasuredView mv;
  mv.frame = v.frame;
  mv.image = v.image;
  mv.hits = h.hits;
  mv.distanceMm = h.distanceMm;
  mv.box = region.box;
  mv.regionPixels = region.pixels;
  mv.maskPixels = region.pixels;
  mv.regionComponents = region.components;
  mv.truncated = region.box.x <= 1 || region.box.y <= 1 || region.box.x + region.box.width >= cam.width - 1 ||
                 region.box.y + region.box.height >= cam.height - 1;
  double mmPerPx = 0;  // the footprint at the defect, for the crop's scale bar
  std::vector<cv::Point2d> centreLine;  // a crack's profiles' centres in this image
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
    mmPerPx = m.pixelSizeMm;
    if (makeCrop)
      for (const auto& p : m.profiles)
        if (const auto px = cam.project(p.point)) centreLine.emplace_back(px->x(), px->y());
    out.crack = std::move(m);
  } else {
    // The area on the region the image shows, not the mask as drawn (region_refine.h).
    const auto r = quantify::refineRegion(bgr, region.mask, region.box, refine);
    quantify::MarginProfile profile(region.mask, region.box);  // of the mask as drawn
    ViewMargin margin;
    if (r.refined) {
      margin.offsetPx = profile.offsetFor(r.refinedPixels);
      region.mask = r.mask;
      region.pixels = r.refinedPixels;
      region.box = cv::boundingRect(r.mask);
      mv.box = region.box;
      mv.regionPixels = region.pixels;
      mv.boundary = "image";
    } else {
      mv.boundaryNote = r.reason;
      if (r.confirmed) margin.offsetPx = 0.0;
      else if (profile.pixels() > 0) margin.profile = std::move(profile);
    }
    mv.boundaryChecked = r.refined || r.confirmed;
    auto m = quantify::measureArea(backend, region.mask, cam, al.depth, al.sx, al.sy, al.area);
    // A mask the image could not check (it does not show the defect apart, or the cut was implausible) is good
    // to about the band a model's outline errs by, all round its outline: its uncertainty where the run has no
    // margin to move it by (applied with the margin, quantify_stage).
    if (margin.profile && r.bandPx > 0) margin.bandMm2 = m.perimeterPx * r.bandPx * m.area.value / region.pixels;
    if (margin.profile || margin.offsetPx) out.margin = std::move(margin);
    mv.values = quantify::areaValues(m);
    // The region's mean footprint: its area over its pixels (tilt included).
    if (region.pixels > 0 && m.area.value > 0) mmPerPx = std::sqrt(m.area.value / region.pixels);
  }
  if (makeCrop) out.crop = crop(bgr, region, instance.cls, mmPerPx, centreLine, *v.mask);
  out.view = std::move(mv);
  return out;
}

}  // namespace dm::run
