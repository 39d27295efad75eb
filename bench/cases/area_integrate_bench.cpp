// area_integrate: GPU (inputs resident on the device) vs the reference twin vs OpenCV doing the same job
// (mask from the class bits, finite test, masked sum, count and bounding rectangle).
#include <chrono>
#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "cases.h"
#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/area_integrate.h"
#include "kernels-ref/area_integrate.h"
#include "support/random_image.h"

namespace dm::bench {

namespace {

using iface::AreaQuery;
using iface::AreaResult;

AreaResult opencvArea(const cv::Mat& map, const cv::Mat& raster, std::uint16_t classMask) {
  cv::Mat bits, region, finite, valid;
  cv::bitwise_and(raster, cv::Scalar(classMask), bits);
  cv::compare(bits, 0, region, cv::CMP_NE);
  cv::compare(cv::abs(map), std::numeric_limits<float>::max(), finite, cv::CMP_LE);  // false for NaN and inf
  cv::bitwise_and(region, finite, valid);
  AreaResult r;
  r.count = static_cast<std::uint64_t>(cv::countNonZero(region));
  r.validCount = static_cast<std::uint64_t>(cv::countNonZero(valid));
  cv::Mat zeroed = cv::Mat::zeros(map.size(), CV_32F);
  map.copyTo(zeroed, valid);
  r.sum = cv::sum(zeroed)[0];
  if (r.count) {
    const cv::Rect box = cv::boundingRect(region);
    r.minX = box.x;
    r.minY = box.y;
    r.maxX = box.x + box.width - 1;
    r.maxY = box.y + box.height - 1;
  }
  return r;
}

std::string compare(const AreaResult& g, const AreaResult& r, double tol, const char* who) {
  std::ostringstream s;
  if (g.count != r.count || g.validCount != r.validCount || g.minX != r.minX || g.maxX != r.maxX || g.minY != r.minY ||
      g.maxY != r.maxY)
    s << who << ": counts or box differ; ";
  if (std::abs(g.sum - r.sum) > tol) s << who << ": sum " << g.sum << " vs ref " << r.sum << "; ";
  return s.str();
}

}  // namespace

std::vector<Case> areaIntegrateCases(engine::Context& ctx) {
  std::vector<Case> out;
  for (auto [w, h] : {std::pair<unsigned, unsigned>{1920, 1080}, std::pair<unsigned, unsigned>{3840, 2160}}) {
    struct State {
      test::RandomAreaImage im;
      engine::Buffer map, raster;
      cv::Mat cvMap, cvRaster;
      std::unique_ptr<engine::AreaIntegrate> kernel;
    };
    auto s = std::make_shared<State>();
    s->im = test::randomAreaImage(w, h, 42, 0.02, 0.2, 1);
    s->map = engine::deviceBufferFrom<float>(ctx, s->im.map, "bench-area-map");
    s->raster = engine::rasterBuffer(ctx, s->im.raster, "bench-area-raster");
    s->cvMap = cv::Mat(static_cast<int>(h), static_cast<int>(w), CV_32F, s->im.map.data());
    s->cvRaster = cv::Mat(static_cast<int>(h), static_cast<int>(w), CV_16U, s->im.raster.data());
    s->kernel = std::make_unique<engine::AreaIntegrate>(ctx);
    const AreaQuery q{0x1ff};
    Case c;
    c.kernel = "area_integrate";
    c.size = std::to_string(w) + "x" + std::to_string(h);
    c.bytes = static_cast<double>(w) * h * (4 + 2);  // map + raster read once
    c.verify = [s, q, w, h] {
      const iface::AreaImage view{w, h, s->im.map, s->im.raster, {}};
      const AreaResult r = ref::areaIntegrate(view, q);
      const double absSum = ref::areaAbsSum(view, q);
      const double tol = s->kernel->sumTolerance() * absSum;
      return compare(s->kernel->run(s->map, s->raster, nullptr, w, h, q), r, tol, "gpu") +
             compare(opencvArea(s->cvMap, s->cvRaster, q.classMask), r, 1e-6 * absSum, "opencv");
    };
    c.gpu = [s, q, w, h] {
      Timing t;
      t.wallNs = timeNs([&] { s->kernel->run(s->map, s->raster, nullptr, w, h, q); });
      t.gpuNs = s->kernel->lastGpuNs();
      return t;
    };
    c.reference = [s, q, w, h] { return timeNs([&] { ref::areaIntegrate({w, h, s->im.map, s->im.raster, {}}, q); }); };
    c.peerName = "opencv";
    c.peer = [s, q] { return timeNs([&] { opencvArea(s->cvMap, s->cvRaster, q.classMask); }); };
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace dm::bench
