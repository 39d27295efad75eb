#include "harness.h"

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace dm::bench {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

bool Options::selects(const std::string& kernel) const {
  if (filter.empty() || kernel == "copy") return true;
  std::size_t from = 0;
  while (from <= filter.size()) {
    const std::size_t comma = std::min(filter.find(',', from), filter.size());
    const std::string part = filter.substr(from, comma - from);
    if (!part.empty() && kernel.find(part) != std::string::npos) return true;
    from = comma + 1;
  }
  return false;
}

std::vector<Row> runCases(const std::vector<Case>& cases, const Options& options) {
  std::vector<Row> rows;
  for (const Case& c : cases) {
    if (!options.selects(c.kernel)) continue;
    std::fprintf(stderr, "bench: %s %s\n", c.kernel.c_str(), c.size.c_str());
    Row r{c.kernel, c.size, "", c.peerName, c.bytes};
    r.verdict = c.verify();  // also warms up the pipeline (compiled at the first dispatch on lavapipe)
    if (r.verdict.empty()) r.verdict = "ok";
    std::vector<double> gpu, wall, ref, peer;
    for (int i = 0; i < options.reps; ++i) {
      const Timing t = c.gpu();
      gpu.push_back(t.gpuNs);
      wall.push_back(t.wallNs);
      ref.push_back(c.reference());
      if (c.peer) peer.push_back(c.peer());
    }
    r.gpuNs = median(gpu);
    r.wallNs = median(wall);
    r.refNs = median(ref);
    r.peerNs = median(peer);
    if (c.figures) r.figures = c.figures();
    rows.push_back(r);
  }
  return rows;
}

}  // namespace dm::bench
