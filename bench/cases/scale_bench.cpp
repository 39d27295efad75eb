// depth_warp (512x512 depth to 1920x1080 and 3840x2160 RGB) and scale_map on the synthetic sensor's geometry:
// GPU (timestamps; inputs and ray maps resident) vs the reference twins. Verified before timing: winners of
// raster+resolve on the GPU's vertices identical to the reference's, depths within 1e-5.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>
#include <tuple>

#include "cases.h"
#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/depth_warp.h"
#include "engine/kernels/scale_map.h"
#include "kernels-ref/depth_warp.h"
#include "kernels-ref/scale_map.h"
#include "scale/align.h"
#include "synth/sensor.h"

namespace dm::bench {

std::vector<Case> scaleCases(engine::Context& ctx) {
  std::vector<Case> out;
  for (auto [w, h] : {std::pair{1920, 1080}, std::pair{3840, 2160}}) {
    struct State {
      synth::Sensor sensor;
      std::vector<std::uint16_t> depth;
      std::vector<iface::vec2> depthRays, rgbRays;
      engine::Buffer depthRaysGpu, rgbRaysGpu;
      iface::DepthProjectParams pp;
      iface::ScaleMapParams sp;
      std::unique_ptr<engine::DepthWarp> warp;
      std::unique_ptr<engine::ScaleMap> map;
      std::vector<float> refDepth;
    };
    auto s = std::make_shared<State>();
    s->sensor = synth::femtoBoltLike(w, h, 512, 512);
    // A wall 650 mm away, tilted 20 degrees, with a pilaster-like step: a typical frame.
    s->depth.resize(512 * 512);
    for (int v = 0; v < 512; ++v)
      for (int u = 0; u < 512; ++u) {
        const auto r = s->sensor.depth.unproject(Eigen::Vector2d(u, v));
        double z = r ? 650.0 / (1.0 + 0.36 * r->x()) : 0;
        if (u > 300 && u < 380) z -= 300;
        s->depth[static_cast<std::size_t>(v) * 512 + u] =
            static_cast<std::uint16_t>(z > 0 && z < 3000 ? std::lround(z) : 0);
      }
    s->depthRays = scale::rayMap(s->sensor.depth);
    s->rgbRays = scale::rayMap(s->sensor.rgb);
    s->depthRaysGpu = engine::deviceBufferFrom<iface::vec2>(ctx, s->depthRays, "bench-depth-rays");
    s->rgbRaysGpu = engine::deviceBufferFrom<iface::vec2>(ctx, s->rgbRays, "bench-rgb-rays");
    s->pp = scale::projectParams(s->sensor.depth, s->sensor.rgb, s->sensor.depthToRgb, 1.0);
    const float edgeRel = static_cast<float>(std::sqrt(2.0) * std::tan(80.0 * M_PI / 180) / s->sensor.depth.fx);
    s->sp = {static_cast<std::uint32_t>(w),
             static_cast<std::uint32_t>(h),
             static_cast<float>(s->sensor.rgb.fx),
             static_cast<float>(s->sensor.rgb.fy),
             10,
             edgeRel,
             0,
             scale::areaStep(s->sensor.rgb.fx / s->sensor.depth.fx),
             s->sensor.rgb.hasDistortion() ? 1u : 0u};
    s->warp = std::make_unique<engine::DepthWarp>(ctx);
    s->map = std::make_unique<engine::ScaleMap>(ctx);
    const std::size_t pixels = static_cast<std::size_t>(w) * h;
    const std::string size = "512^2->" + std::to_string(w) + "x" + std::to_string(h);

    Case warp;
    warp.kernel = "depth_warp";
    warp.size = size;
    warp.bytes = 512.0 * 512 * (2 + 8 + 16 + 3 * 16) + pixels * (4 * 3 + 4 * 2 + 4);  // passes over vertices and pixels
    warp.verify = [s, &ctx, pixels, edgeRel] {
      s->warp->run(s->depth, s->depthRaysGpu, s->pp, 10, edgeRel);
      std::vector<iface::vec4> gv(s->depth.size());
      engine::download(ctx, s->warp->vertices(), gv.data(), gv.size() * sizeof(iface::vec4));
      const auto rr = ref::depthRaster(
          {s->pp.depth_width, s->pp.depth_height, s->pp.out_width, s->pp.out_height, 10, edgeRel, 0, 0}, gv);
      const std::vector<std::uint32_t> gw = s->warp->downloadWinners();
      std::vector<float> gd(pixels);
      engine::download(ctx, s->warp->alignedDepth(), gd.data(), pixels * 4);
      if (gw != rr.winner) return std::string("winners differ");
      for (std::size_t i = 0; i < pixels; ++i)
        if (std::abs(gd[i] - rr.depth[i]) > 1e-5f * rr.depth[i]) return std::string("depth differs");
      s->refDepth = rr.depth;
      return std::string();
    };
    // Each pass's device time, per repetition, for the figures (the median of each).
    auto passNs = std::make_shared<std::map<std::string, std::vector<double>>>();
    warp.gpu = [s, edgeRel, passNs] {
      Timing t;
      t.wallNs = timeNs([&] { s->warp->run(s->depth, s->depthRaysGpu, s->pp, 10, edgeRel); });
      t.gpuNs = s->warp->lastGpuNs();
      for (const auto& k : s->warp->lastTimings()) (*passNs)[k.label].push_back(k.ns);
      return t;
    };
    warp.reference = [s, edgeRel] {
      return timeNs([&] {
        const auto v = ref::depthProject(s->pp, s->depth, s->depthRays);
        ref::depthRaster({s->pp.depth_width, s->pp.depth_height, s->pp.out_width, s->pp.out_height, 10, edgeRel, 0, 0},
                         v);
      });
    };
    // The peer: OpenCV's cv::rgbd::registerDepth on the same depth image and rig. It splats each depth pixel
    // to one RGB pixel (no surface between them) and models no depth-camera distortion (it takes the depth
    // camera's K alone); 16-bit depth is in mm for it, so the transform's translation is in metres.
    warp.peerName = "registerDepth";
    auto cvInputs = std::make_shared<std::tuple<cv::Mat, cv::Mat, cv::Mat, cv::Mat, cv::Mat>>();
    {
      auto& [kd, kr, dist, rt, depth] = *cvInputs;
      const auto& dc = s->sensor.depth;
      const auto& rc = s->sensor.rgb;
      kd = (cv::Mat_<double>(3, 3) << dc.fx, 0, dc.cx, 0, dc.fy, dc.cy, 0, 0, 1);
      kr = (cv::Mat_<double>(3, 3) << rc.fx, 0, rc.cx, 0, rc.fy, rc.cy, 0, 0, 1);
      dist = cv::Mat(1, 8, CV_64F);
      for (int i = 0; i < 8; ++i) dist.at<double>(i) = rc.dist[i];
      rt = cv::Mat::eye(4, 4, CV_64F);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) rt.at<double>(r, c) = s->sensor.depthToRgb.R(r, c);
        rt.at<double>(r, 3) = s->sensor.depthToRgb.t(r) / 1000.0;
      }
      depth = cv::Mat(512, 512, CV_16U, s->depth.data());
    }
    auto registered = std::make_shared<cv::Mat>();
    warp.peer = [cvInputs, registered, w, h] {
      const auto& [kd, kr, dist, rt, depth] = *cvInputs;
      return timeNs([&] { cv::rgbd::registerDepth(kd, kr, dist, rt, depth, cv::Size(w, h), *registered, false); });
    };
    // Coverage: the fraction of RGB pixels given a depth, by depth_warp and by registerDepth (with and without
    // its 2x2 dilation).
    warp.figures = [s, cvInputs, registered, pixels, w, h, passNs] {
      const double ours =
          double(std::count_if(s->refDepth.begin(), s->refDepth.end(), [](float d) { return d > 0; })) / pixels;
      const auto& [kd, kr, dist, rt, depth] = *cvInputs;
      cv::Mat dilated;
      cv::rgbd::registerDepth(kd, kr, dist, rt, depth, cv::Size(w, h), dilated, true);
      std::vector<std::pair<std::string, double>> f{
          {"coverage", ours},
          {"registerDepth_coverage", double(cv::countNonZero(*registered)) / pixels},
          {"registerDepth_dilated_coverage", double(cv::countNonZero(dilated)) / pixels}};
      for (const auto& [label, ns] : *passNs)
        f.emplace_back(label + "_ms", median(ns) * 1e-6);  // e.g. depth_warp_raster64_ms
      return f;
    };
    out.push_back(std::move(warp));

    // At the pipeline's own step (scale::areaStep: whole quads), and at a step 2 pixels longer (a user's
    // --area-step that is not a multiple of 4 takes the lattice walk).
    for (const std::uint32_t step : {s->sp.step, s->sp.step + 2}) {
      iface::ScaleMapParams sp = s->sp;
      sp.step = step;
      Case map;
      map.kernel = "scale_map";
      map.size = std::to_string(w) + "x" + std::to_string(h) + " step " + std::to_string(step);
      map.bytes = pixels * (4.0 + 8 + 12);  // must move: depth and rays read once, three outputs written
      map.verify = [s, sp, &ctx, pixels, edgeRel] {
        // Its input is depth_warp's output: made here when depth_warp's case did not run (`--filter scale_map`).
        if (s->refDepth.empty()) {
          s->warp->run(s->depth, s->depthRaysGpu, s->pp, 10, edgeRel);
          std::vector<iface::vec4> gv(s->depth.size());
          engine::download(ctx, s->warp->vertices(), gv.data(), gv.size() * sizeof(iface::vec4));
          s->refDepth = ref::depthRaster(
              {s->pp.depth_width, s->pp.depth_height, s->pp.out_width, s->pp.out_height, 10, edgeRel, 0, 0}, gv).depth;
        }
        s->map->run(s->warp->alignedDepth(), s->rgbRaysGpu, sp);
        const auto r = ref::scaleMap(sp, s->refDepth, s->rgbRays);
        std::vector<float> area(pixels), sx(pixels);
        engine::download(ctx, s->map->area(), area.data(), pixels * 4);
        engine::download(ctx, s->map->sx(), sx.data(), pixels * 4);
        // The same NaN pattern, and values within `rel` of the reference's.
        auto agrees = [](float got, float want, float rel) {
          return std::isnan(got) == std::isnan(want) && (std::isnan(want) || std::abs(got - want) <= rel * want);
        };
        for (std::size_t i = 0; i < pixels; ++i) {
          if (!agrees(area[i], r.area[i], 1e-4f)) return std::string("area differs");
          if (!agrees(sx[i], r.sx[i], 1e-6f)) return std::string("sx differs");
        }
        return std::string();
      };
      map.gpu = [s, sp] {
        Timing t;
        t.wallNs = timeNs([&] { s->map->run(s->warp->alignedDepth(), s->rgbRaysGpu, sp); });
        t.gpuNs = s->map->lastGpuNs();
        return t;
      };
      map.reference = [s, sp] { return timeNs([&] { ref::scaleMap(sp, s->refDepth, s->rgbRays); }); };
      out.push_back(std::move(map));
    }
  }
  return out;
}

}  // namespace dm::bench
