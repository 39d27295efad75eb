#include "grid.h"

#include <algorithm>
#include <numeric>

#include "context.h"
#include "error.h"

namespace dm::engine {

std::uint64_t lcm64(std::uint64_t a, std::uint64_t b) { return std::lcm(a, b); }

GroupGrid groupGrid(std::uint64_t groups, const DeviceLimits& limits) {
  GroupGrid g;
  g.total = groups;
  if (groups == 0) return g;
  const std::uint64_t maxX = limits.maxWorkGroupCount[0];
  if (groups <= maxX) {
    g.x = static_cast<std::uint32_t>(groups);
    return g;
  }
  const std::uint64_t y = (groups + maxX - 1) / maxX;
  if (y > limits.maxWorkGroupCount[1])
    throw EngineError("dispatch of " + std::to_string(groups) + " work groups exceeds the device's grid limits");
  g.y = static_cast<std::uint32_t>(y);
  g.x = static_cast<std::uint32_t>((groups + y - 1) / y);
  return g;
}

std::vector<Chunk> chunks(std::uint64_t elements, std::uint64_t maxElementBytes, std::uint64_t granule,
                          const DeviceLimits& limits) {
  std::vector<Chunk> out;
  if (elements == 0) return out;
  if (granule == 0 || maxElementBytes == 0) throw EngineError("chunks: granule and element size must be > 0");
  // The kernels index elements with 32-bit uints: keep a chunk below 2^31 elements as well.
  std::uint64_t cap = std::min<std::uint64_t>(limits.maxStorageBufferRange / maxElementBytes, 1ull << 31);
  cap = cap / granule * granule;
  if (cap == 0)
    throw EngineError("chunks: a granule of " + std::to_string(granule) + " elements of " +
                      std::to_string(maxElementBytes) + " bytes exceeds the storage-buffer range");
  for (std::uint64_t first = 0; first < elements; first += cap) out.push_back({first, std::min(cap, elements - first)});
  return out;
}

}  // namespace dm::engine

namespace dm::engine {
std::uint32_t pickLocalSize(const DeviceLimits& limits, std::uint32_t preferred,
                            std::uint32_t sharedBytesPerInvocation) {
  std::uint32_t n = preferred;
  while (n > 1 && (n > limits.maxWorkGroupInvocations || n > limits.maxWorkGroupSize[0] ||
                   static_cast<std::uint64_t>(n) * sharedBytesPerInvocation > limits.maxSharedMemoryBytes))
    n /= 2;
  return n;
}
}  // namespace dm::engine
