// The Python module `defectmap._defectmap` (pybind11): the pipeline, its results' point cloud, and the four
// kernels on numpy arrays with the device choice. host/python/defectmap/__init__.py is the public face
// (README "Python"); the kernels return what their reference twins return, on the device asked for.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/backend.h"
#include "core/version.h"
#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/scale_map.h"
#include "geom/camera.h"
#include "geom/pose.h"
#include "kernels-ref/scale_map.h"
#include "report/ply.h"
#include "run/config.h"
#include "run/device_probe.h"
#include "run/pipeline.h"
#include "run/run_log.h"
#include "scale/align.h"
#include "vote/vote.h"

namespace py = pybind11;
using namespace dm;

namespace {

template <class T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

// One backend per device spec, made at its first use and kept (a Vulkan context and its pipelines are
// expensive to make); released before the interpreter exits.
std::map<std::string, std::unique_ptr<Backend>>& backends() {
  static std::map<std::string, std::unique_ptr<Backend>> b;
  return b;
}

Backend& backendFor(const std::string& device) {
  const std::string spec = Backend::resolveSpec(device);
  auto& slot = backends()[spec];
  if (!slot) slot = run::openBackend(spec);
  return *slot;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

// A 2-D array's (height, width), checked.
std::pair<int, int> shape2(const py::array& a, const char* name) {
  require(a.ndim() == 2, std::string(name) + ": expected a 2-D array (height, width), got " + std::to_string(a.ndim()) + "-D");
  return {static_cast<int>(a.shape(0)), static_cast<int>(a.shape(1))};
}

geom::Pose poseFrom(const Array<double>& m, const char* name) {
  require(m.ndim() == 2 && ((m.shape(0) == 4 || m.shape(0) == 3) && m.shape(1) == 4),
          std::string(name) + ": expected a 4x4 (or 3x4) rigid transform");
  auto r = m.unchecked<2>();
  geom::Pose p;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.R(i, j) = r(i, j);
    p.t(i) = r(i, 3);
  }
  require((p.R.transpose() * p.R - Eigen::Matrix3d::Identity()).norm() < 1e-6, std::string(name) + ": the rotation is not orthonormal");
  return p;
}

template <class T>
py::array_t<T> toNumpy(std::vector<T> v, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, heap->data(), owner);
}

py::array_t<float> depthWarp(const Array<std::uint16_t>& depth, const geom::Camera& depthCam, const geom::Camera& rgbCam,
                             const Array<double>& depthToRgb, double depthScaleMm, double outScale,
                             const std::string& device) {
  const auto [h, w] = shape2(depth, "depth");
  require(w == depthCam.width && h == depthCam.height,
          "depth: " + std::to_string(w) + "x" + std::to_string(h) + " pixels, the depth camera is " +
              std::to_string(depthCam.width) + "x" + std::to_string(depthCam.height));
  scale::AlignOptions o;
  o.outScale = outScale;
  scale::Aligner aligner(backendFor(device), depthCam, rgbCam, poseFrom(depthToRgb, "depth_to_rgb"), depthScaleMm, o);
  auto maps = aligner.alignMaps({depth.data(), static_cast<std::size_t>(depth.size())});
  const auto& out = aligner.outputCamera();
  return toNumpy(std::move(maps.depth), {out.height, out.width});
}

py::tuple scaleMap(const Array<float>& depth, const geom::Camera& cam, std::uint32_t step, float edgeAbsMm,
                   float edgeRel, const std::string& device) {
  const auto [h, w] = shape2(depth, "depth");
  require(w == cam.width && h == cam.height,
          "depth: " + std::to_string(w) + "x" + std::to_string(h) + " pixels, the camera is " +
              std::to_string(cam.width) + "x" + std::to_string(cam.height));
  require(step >= 1, "step: must be at least 1");
  const auto rays = scale::rayMap(cam);
  const iface::ScaleMapParams p{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h), static_cast<float>(cam.fx),
                                static_cast<float>(cam.fy), edgeAbsMm, edgeRel, 0, step,
                                cam.hasDistortion() ? 1u : 0u};
  const std::span<const float> d(depth.data(), static_cast<std::size_t>(depth.size()));
  const std::size_t n = d.size();
  Backend& backend = backendFor(device);
  ref::ScaleMaps m;
  if (engine::Context* ctx = backend.context()) {
    engine::ScaleMap kernel(*ctx);
    const auto db = engine::deviceBufferFrom<float>(*ctx, d, "py-depth");
    const auto rb = engine::deviceBufferFrom<iface::vec2>(*ctx, rays, "py-rays");
    kernel.run(db, rb, p);
    m.sx.resize(n), m.sy.resize(n), m.area.resize(n);
    engine::download(*ctx, kernel.sx(), m.sx.data(), n * 4);
    engine::download(*ctx, kernel.sy(), m.sy.data(), n * 4);
    engine::download(*ctx, kernel.area(), m.area.data(), n * 4);
    backend.requireNoValidationErrors("scale_map");
  } else {
    m = ref::scaleMap(p, d, rays);
  }
  return py::make_tuple(toNumpy(std::move(m.sx), {h, w}), toNumpy(std::move(m.sy), {h, w}),
                        toNumpy(std::move(m.area), {h, w}));
}

py::dict projectVote(const Array<float>& points, const py::list& views, float depthTolAbs, float depthTolRel,
                     const std::string& device) {
  require(points.ndim() == 2 && (points.shape(1) == 3 || points.shape(1) == 4), "points: expected an (N, 3) array (mm)");
  const auto n = static_cast<std::size_t>(points.shape(0));
  const int cols = static_cast<int>(points.shape(1));
  std::vector<iface::vec4> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = points.data() + i * cols;
    pts[i] = {p[0], p[1], p[2], 1};
  }
  // Keep every view's arrays alive (and contiguous) while the kernel reads them.
  std::vector<Array<std::uint16_t>> masks;
  std::vector<Array<float>> depths;
  std::vector<vote::View> vs;
  for (std::size_t k = 0; k < views.size(); ++k) {
    const py::dict v = views[k].cast<py::dict>();
    const std::string at = "views[" + std::to_string(k) + "]";
    require(v.contains("camera") && v.contains("pose") && v.contains("mask"), at + ": needs camera, pose and mask");
    vote::View view;
    view.camera = v["camera"].cast<geom::Camera>();
    view.pose = poseFrom(v["pose"].cast<Array<double>>(), (at + ".pose").c_str());
    view.globalIndex = static_cast<std::uint32_t>(k);
    masks.push_back(v["mask"].cast<Array<std::uint16_t>>());
    std::tie(view.maskHeight, view.maskWidth) = shape2(masks.back(), (at + ".mask").c_str());
    view.mask = {masks.back().data(), static_cast<std::size_t>(masks.back().size())};
    if (v.contains("depth") && !v["depth"].is_none()) {
      depths.push_back(v["depth"].cast<Array<float>>());
      std::tie(view.depthHeight, view.depthWidth) = shape2(depths.back(), (at + ".depth").c_str());
      view.depth = {depths.back().data(), static_cast<std::size_t>(depths.back().size())};
    }
    vs.push_back(view);
  }
  vote::VoteOptions o;
  o.depthTolAbs = depthTolAbs;
  o.depthTolRel = depthTolRel;
  o.check();
  const auto votes = vote::countVotes(backendFor(device), pts, {}, {}, vs, o);
  std::vector<std::uint32_t> obs(n), any(n), per(n * iface::PV_CLASSES);
  for (std::size_t i = 0; i < n; ++i) {
    obs[i] = votes[i].observations;
    any[i] = votes[i].anyDefect;
    for (std::size_t c = 0; c < iface::PV_CLASSES; ++c) per[i * iface::PV_CLASSES + c] = votes[i].perClass[c];
  }
  py::dict r;
  r["observations"] = toNumpy(std::move(obs), {static_cast<py::ssize_t>(n)});
  r["any_defect"] = toNumpy(std::move(any), {static_cast<py::ssize_t>(n)});
  r["per_class"] = toNumpy(std::move(per), {static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(iface::PV_CLASSES)});
  return r;
}

py::dict areaIntegrate(const Array<float>& map, const Array<std::uint16_t>& raster, std::uint32_t classMask,
                       const std::optional<Array<std::int32_t>>& labels, std::optional<std::int32_t> label,
                       const std::string& device) {
  const auto [h, w] = shape2(map, "area_map");
  require(shape2(raster, "raster") == std::make_pair(h, w), "raster: must have the area map's shape");
  require(classMask > 0 && classMask <= 0xffff, "class_mask: a 16-bit class bitmask, not 0");
  require(label.has_value() == labels.has_value(), "labels and label: give both or neither");
  iface::AreaImage image{static_cast<std::uint32_t>(w), static_cast<std::uint32_t>(h),
                         {map.data(), static_cast<std::size_t>(map.size())},
                         {raster.data(), static_cast<std::size_t>(raster.size())},
                         {}};
  iface::AreaQuery q{static_cast<std::uint16_t>(classMask)};
  if (labels) {
    require(shape2(*labels, "labels") == std::make_pair(h, w), "labels: must have the area map's shape");
    image.labels = {labels->data(), static_cast<std::size_t>(labels->size())};
    q.useLabel = true;
    q.label = *label;
  }
  const iface::AreaResult a = backendFor(device).integrate(image, q);
  py::dict r;
  r["sum"] = a.sum;
  r["count"] = a.count;
  r["valid_count"] = a.validCount;
  r["bbox"] = a.empty() ? py::object(py::none()) : py::object(py::make_tuple(a.minX, a.minY, a.maxX, a.maxY));
  return r;
}

py::dict runPipeline(const std::filesystem::path& dataset, const std::filesystem::path& out,
                     const std::optional<std::filesystem::path>& config, const std::string& device) {
  run::RunConfig cfg;
  if (config) run::applyConfigFile(*config, cfg);
  if (!device.empty()) cfg.device = device;  // else the config's, else $DEFECTMAP_DEVICE, else auto
  cfg.scene = dataset;
  cfg.out = out;
  run::RunSummary s;
  {
    py::gil_scoped_release free;  // a run takes seconds to hours; other Python threads go on
    run::startRun(cfg.out);       // checks the folder before the log is opened in it
    const run::RunLog log(cfg.out);
    s = run::runPipeline(cfg);
  }
  py::dict r;
  r["defects"] = s.defects;
  r["points"] = s.points;
  r["frames_used"] = s.framesUsed;
  r["device"] = s.device;
  return r;
}

py::dict readPoints(const std::filesystem::path& ply) {
  const report::LabelledCloud c = report::readPly(ply);
  const std::size_t n = c.points.size();
  std::vector<float> xyz(n * 3);
  std::vector<std::uint8_t> rgb(n * 3);
  std::vector<std::int32_t> cls(n), inst(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) xyz[i * 3 + k] = c.points[i][k], rgb[i * 3 + k] = c.rgb[i][k];
    cls[i] = c.cls[i];
    inst[i] = c.instance[i];
  }
  const auto N = static_cast<py::ssize_t>(n);
  py::dict r;
  r["points"] = toNumpy(std::move(xyz), {N, 3});
  r["colors"] = toNumpy(std::move(rgb), {N, 3});
  r["classes"] = toNumpy(std::move(cls), {N});
  r["instances"] = toNumpy(std::move(inst), {N});
  return r;
}

}  // namespace

PYBIND11_MODULE(_defectmap, m) {
  m.doc() = "defectmap's C++ engine (use the defectmap package, not this module)";
  m.def("version", &fullVersion);

  py::class_<geom::Camera>(m, "Camera", "Pinhole camera with OpenCV distortion (k1 k2 p1 p2 k3 k4 k5 k6); pixel centres at integers")
      .def(py::init([](int width, int height, double fx, double fy, double cx, double cy, std::vector<double> dist) {
             require(width > 0 && height > 0 && fx > 0 && fy > 0, "Camera: width, height, fx and fy must be positive");
             require(dist.size() <= 8, "Camera: at most 8 distortion coefficients (k1 k2 p1 p2 k3 k4 k5 k6)");
             geom::Camera c;
             c.width = width, c.height = height, c.fx = fx, c.fy = fy, c.cx = cx, c.cy = cy;
             for (std::size_t i = 0; i < dist.size(); ++i) c.dist[i] = dist[i];
             return c;
           }),
           py::arg("width"), py::arg("height"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
           py::arg("dist") = std::vector<double>{})
      .def_readonly("width", &geom::Camera::width)
      .def_readonly("height", &geom::Camera::height)
      .def_readonly("fx", &geom::Camera::fx)
      .def_readonly("fy", &geom::Camera::fy)
      .def_readonly("cx", &geom::Camera::cx)
      .def_readonly("cy", &geom::Camera::cy)
      .def_property_readonly("dist", [](const geom::Camera& c) { return std::vector<double>(c.dist.begin(), c.dist.end()); })
      .def("__repr__", [](const geom::Camera& c) {
        return "Camera(" + std::to_string(c.width) + "x" + std::to_string(c.height) + ", fx=" + std::to_string(c.fx) +
               ", fy=" + std::to_string(c.fy) + ")";
      });

  m.def("run", &runPipeline, py::arg("dataset"), py::arg("out"), py::arg("config") = py::none(), py::arg("device") = "");
  m.def("read_points", &readPoints, py::arg("ply"));
  m.def("depth_warp", &depthWarp, py::arg("depth"), py::arg("depth_camera"), py::arg("rgb_camera"),
        py::arg("depth_to_rgb"), py::arg("depth_scale_mm") = 1.0, py::arg("out_scale") = 1.0, py::arg("device") = "");
  m.def("scale_map", &scaleMap, py::arg("depth"), py::arg("camera"), py::arg("step") = 1, py::arg("edge_abs_mm") = 10.0f,
        py::arg("edge_rel") = 0.0f, py::arg("device") = "");
  m.def("project_vote", &projectVote, py::arg("points"), py::arg("views"), py::arg("depth_tol_abs") = 15.0f,
        py::arg("depth_tol_rel") = 0.02f, py::arg("device") = "");
  m.def("area_integrate", &areaIntegrate, py::arg("area_map"), py::arg("raster"), py::arg("class_mask") = 0xffff,
        py::arg("labels") = py::none(), py::arg("label") = py::none(), py::arg("device") = "");
  m.def("_release_devices", [] { backends().clear(); });
  py::module_::import("atexit").attr("register")(py::cpp_function([] { backends().clear(); }));
}
