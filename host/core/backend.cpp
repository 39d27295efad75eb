#include "backend.h"

#include <cstdlib>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/area_integrate.h"
#include "engine/kernels/depth_warp.h"
#include "engine/kernels/project_vote.h"
#include "engine/kernels/scale_map.h"
#include "kernels-ref/area_integrate.h"
#include "kernels-ref/depth_warp.h"
#include "kernels-ref/project_vote.h"
#include "kernels-ref/scale_map.h"

namespace dm {

using iface::vec2;
using iface::vec4;

namespace {

iface::DepthRasterParams rasterParams(const AlignParams& p) {
  return {p.project.depth_width, p.project.depth_height, p.project.out_width, p.project.out_height,
          p.edgeAbsMm,           p.edgeRel,              0,                   0};
}

// ---- the reference twins ----

class RefAlign final : public AlignKernel {
 public:
  RefAlign(const AlignParams& p, std::span<const vec2> depthRays, std::span<const vec2> outRays)
      : p_(p), depthRays_(depthRays.begin(), depthRays.end()), outRays_(outRays.begin(), outRays.end()) {}
  DepthAndArea run(std::span<const std::uint16_t> depth) override {
    const auto verts = ref::depthProject(p_.project, depth, depthRays_);
    auto r = ref::depthRaster(rasterParams(p_), verts);
    auto m = ref::scaleMap(p_.scale, r.depth, outRays_);
    return {std::move(r.depth), std::move(m.area)};
  }

 private:
  AlignParams p_;
  std::vector<vec2> depthRays_, outRays_;
};

class RefVote final : public VoteKernel {
 public:
  RefVote(std::span<const vec4> points, std::span<const std::uint32_t> offsets, std::span<const std::uint32_t> tracks)
      : points_(points.begin(), points.end()),
        offsets_(offsets.begin(), offsets.end()),
        tracks_(tracks.begin(), tracks.end()),
        counts_(points.size() * iface::PV_COUNTS, 0) {
    if (offsets_.empty()) offsets_.assign(points_.size() + 1, 0);
    if (tracks_.empty()) tracks_.push_back(0);
  }
  void add(std::span<const iface::ViewRecord> views, std::span<const std::uint32_t> masks, std::span<const float> depths,
           std::span<const iface::VoteTask> tasks) override {
    ref::projectVote(points_, offsets_, tracks_, views, masks, depths, tasks, counts_);
  }
  std::vector<std::uint32_t> counts() override { return counts_; }
  double kernelSeconds() const override { return 0; }

 private:
  std::vector<vec4> points_;
  std::vector<std::uint32_t> offsets_, tracks_, counts_;
};

class ReferenceBackend final : public Backend {
 public:
  std::string description() const override { return "reference kernels (no Vulkan)"; }
  engine::Context* context() const override { return nullptr; }
  std::uint64_t maxBindingBytes() const override { return UINT64_MAX; }
  std::unique_ptr<AlignKernel> align(const AlignParams& p, std::span<const vec2> d, std::span<const vec2> o) override {
    return std::make_unique<RefAlign>(p, d, o);
  }
  std::unique_ptr<VoteKernel> vote(std::span<const vec4> points, std::span<const std::uint32_t> offsets,
                                   std::span<const std::uint32_t> tracks) override {
    return std::make_unique<RefVote>(points, offsets, tracks);
  }
  iface::AreaResult integrate(const iface::AreaImage& image, const iface::AreaQuery& query) override {
    return ref::areaIntegrate(image, query);
  }
  void requireNoValidationErrors(const std::string&) const override {}
};

// ---- the Vulkan device ----

class DeviceBackend;

class DeviceAlign final : public AlignKernel {
 public:
  DeviceAlign(DeviceBackend& b, const AlignParams& p, std::span<const vec2> depthRays, std::span<const vec2> outRays);
  DepthAndArea run(std::span<const std::uint16_t> depth) override;

 private:
  DeviceBackend& b_;
  AlignParams p_;
  engine::Buffer depthRays_, outRays_;
};

class DeviceVote final : public VoteKernel {
 public:
  DeviceVote(DeviceBackend& b, engine::ProjectVote& kernel) : b_(b), kernel_(kernel) {}
  void add(std::span<const iface::ViewRecord> views, std::span<const std::uint32_t> masks, std::span<const float> depths,
           std::span<const iface::VoteTask> tasks) override;
  std::vector<std::uint32_t> counts() override;
  double kernelSeconds() const override { return kernel_.gpuNs() * 1e-9; }

 private:
  DeviceBackend& b_;
  engine::ProjectVote& kernel_;
};

class DeviceBackend final : public Backend {
 public:
  explicit DeviceBackend(std::unique_ptr<engine::Context> owned) : owned_(std::move(owned)), ctx_(*owned_) {
    ctx_.setValidationSink([this](engine::MessageSeverity s, const std::string& text) {
      if (s == engine::MessageSeverity::Error && firstError_.empty()) firstError_ = text;
    });
  }
  explicit DeviceBackend(engine::Context& borrowed) : ctx_(borrowed), errorsAtStart_(borrowed.validationErrors()) {}

  std::string description() const override {
    return ctx_.info().name + " (" + ctx_.info().driverName + " " + ctx_.info().driverInfo + ")";
  }
  engine::Context* context() const override { return &ctx_; }
  std::uint64_t maxBindingBytes() const override { return ctx_.limits().maxStorageBufferRange; }
  std::unique_ptr<AlignKernel> align(const AlignParams& p, std::span<const vec2> d, std::span<const vec2> o) override {
    std::lock_guard lock(mutex_);
    return std::make_unique<DeviceAlign>(*this, p, d, o);
  }
  std::unique_ptr<VoteKernel> vote(std::span<const vec4> points, std::span<const std::uint32_t> offsets,
                                   std::span<const std::uint32_t> tracks) override {
    std::lock_guard lock(mutex_);
    if (!projectVote_) projectVote_.emplace(ctx_);
    std::vector<std::uint32_t> noTracks;
    if (offsets.empty()) noTracks.assign(points.size() + 1, 0);
    const std::uint32_t dummy = 0;
    projectVote_->setPoints(points, offsets.empty() ? std::span<const std::uint32_t>(noTracks) : offsets,
                            tracks.empty() ? std::span<const std::uint32_t>(&dummy, 1) : tracks);
    return std::make_unique<DeviceVote>(*this, *projectVote_);
  }
  iface::AreaResult integrate(const iface::AreaImage& image, const iface::AreaQuery& query) override {
    std::lock_guard lock(mutex_);
    if (!areaIntegrate_) areaIntegrate_.emplace(ctx_);
    return areaIntegrate_->run(image, query);
  }
  void requireNoValidationErrors(const std::string& during) const override {
    const std::uint32_t n = ctx_.validationErrors() - errorsAtStart_;
    if (n == 0) return;
    throw std::runtime_error("Vulkan validation reported " + std::to_string(n) + " error(s) during " + during +
                             (firstError_.empty() ? std::string(" (see the log)") : ", the first: " + firstError_));
  }

  engine::Context& ctx() { return ctx_; }
  std::mutex& mutex() { return mutex_; }
  engine::DepthWarp& depthWarp() {
    if (!depthWarp_) depthWarp_.emplace(ctx_);
    return *depthWarp_;
  }
  engine::ScaleMap& scaleMap() {
    if (!scaleMap_) scaleMap_.emplace(ctx_);
    return *scaleMap_;
  }

 private:
  std::unique_ptr<engine::Context> owned_;
  engine::Context& ctx_;
  std::uint32_t errorsAtStart_ = 0;
  std::string firstError_;
  std::mutex mutex_;
  std::optional<engine::DepthWarp> depthWarp_;
  std::optional<engine::ScaleMap> scaleMap_;
  std::optional<engine::AreaIntegrate> areaIntegrate_;
  std::optional<engine::ProjectVote> projectVote_;
};

DeviceAlign::DeviceAlign(DeviceBackend& b, const AlignParams& p, std::span<const vec2> depthRays,
                         std::span<const vec2> outRays)
    : b_(b),
      p_(p),
      depthRays_(engine::deviceBufferFrom<vec2>(b.ctx(), depthRays, "depth-rays")),
      outRays_(engine::deviceBufferFrom<vec2>(b.ctx(), outRays, "rgb-rays")) {}

DepthAndArea DeviceAlign::run(std::span<const std::uint16_t> depth) {
  std::lock_guard lock(b_.mutex());
  engine::DepthWarp& warp = b_.depthWarp();
  engine::ScaleMap& map = b_.scaleMap();
  warp.run(depth, depthRays_, p_.project, p_.edgeAbsMm, p_.edgeRel);
  map.run(warp.alignedDepth(), outRays_, p_.scale);
  const std::size_t n = std::size_t(p_.scale.width) * p_.scale.height;
  DepthAndArea out{std::vector<float>(n), std::vector<float>(n)};
  engine::download(b_.ctx(), warp.alignedDepth(), out.depth.data(), n * 4);
  engine::download(b_.ctx(), map.area(), out.area.data(), n * 4);
  return out;
}

void DeviceVote::add(std::span<const iface::ViewRecord> views, std::span<const std::uint32_t> masks,
                     std::span<const float> depths, std::span<const iface::VoteTask> tasks) {
  std::lock_guard lock(b_.mutex());
  kernel_.addBatch(views, masks, depths, tasks);
}

std::vector<std::uint32_t> DeviceVote::counts() {
  std::lock_guard lock(b_.mutex());
  return kernel_.counts();
}

}  // namespace

bool Backend::validSpec(const std::string& spec) {
  return spec == "auto" || spec == "gpu" || spec == "lavapipe" || spec == "cpu" || spec == "ref" ||
         (!spec.empty() && spec.size() < 4 && spec.find_first_not_of("0123456789") == std::string::npos);
}

std::string Backend::resolveSpec(const std::string& given) {
  if (!given.empty()) return given;
  const char* env = std::getenv("DEFECTMAP_DEVICE");
  return env && *env ? std::string(env) : std::string("auto");
}

std::unique_ptr<Backend> Backend::open(const std::string& given) {
  const std::string spec = resolveSpec(given);
  if (!validSpec(spec))
    throw std::invalid_argument("device '" + spec + "'" + (given.empty() ? " (from DEFECTMAP_DEVICE)" : "") +
                                ": expected auto, gpu, lavapipe, ref or a device index");
  if (spec == "ref") return reference();
  engine::ContextOptions o;
  o.device = spec;
  return std::make_unique<DeviceBackend>(std::make_unique<engine::Context>(o));
}

std::unique_ptr<Backend> Backend::onDevice(engine::Context& ctx) { return std::make_unique<DeviceBackend>(ctx); }

std::unique_ptr<Backend> Backend::reference() { return std::make_unique<ReferenceBackend>(); }

}  // namespace dm
