// copy: the bandwidth roof. Reference and peer: std::memcpy of the same bytes on the host.
#include <chrono>
#include <cstring>
#include <memory>
#include <numeric>

#include "cases.h"
#include "engine/buffer.h"
#include "engine/context.h"
#include "engine/kernels/copy.h"

namespace dm::bench {

std::vector<Case> copyCases(engine::Context& ctx) {
  std::vector<Case> out;
  for (std::size_t mib : {64u, 256u}) {
    struct State {
      std::vector<float> host, hostDst;
      engine::Buffer src, dst;
      std::unique_ptr<engine::CopyKernel> kernel;
    };
    auto s = std::make_shared<State>();
    const std::size_t bytes = mib << 20;
    s->host.resize(bytes / 4);
    std::iota(s->host.begin(), s->host.end(), 0.0f);
    s->hostDst.resize(bytes / 4);
    s->src = engine::deviceBufferFrom<float>(ctx, s->host, "bench-copy-src");
    s->dst = engine::Buffer(ctx, bytes, engine::MemoryKind::Device, "bench-copy-dst");
    s->kernel = std::make_unique<engine::CopyKernel>(ctx);
    Case c;
    c.kernel = "copy";
    c.size = std::to_string(mib) + " MiB";
    c.bytes = 2.0 * bytes;
    c.verify = [s, &ctx, bytes] {
      s->kernel->run(s->src, s->dst, bytes);
      std::vector<float> back(bytes / 4);
      engine::download(ctx, s->dst, back.data(), bytes);
      return back == s->host ? std::string() : std::string("copy differs");
    };
    c.gpu = [s, bytes] {
      const double wall = timeNs([&] { s->kernel->run(s->src, s->dst, bytes); });
      return Timing{s->kernel->lastGpuNs(), wall};
    };
    c.reference = [s, bytes] { return timeNs([&] { std::memcpy(s->hostDst.data(), s->host.data(), bytes); }); };
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace dm::bench
