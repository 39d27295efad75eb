// Sizing dispatches to a device: work-group grids that respect maxComputeWorkGroupCount, and chunks of
// a large array that respect the storage-buffer range and offset alignment. Pure arithmetic, tested alone.
#pragma once
#include <cstdint>
#include <vector>

namespace dm::engine {

struct DeviceLimits;

// A 1D count of work groups laid out as x * y (y > 1 only when x would exceed the device's limit).
// Shaders compute group = gl_WorkGroupID.y * x + gl_WorkGroupID.x and return when group >= total.
struct GroupGrid {
  std::uint32_t x = 1, y = 1;
  std::uint64_t total = 0;
};
GroupGrid groupGrid(std::uint64_t groups, const DeviceLimits& limits);

// [first, first + count) in elements.
struct Chunk {
  std::uint64_t first = 0, count = 0;
};
// Splits `elements` into chunks whose bindings fit the device: every chunk's byte range for an element of
// `maxElementBytes` is at most the storage-buffer range, every chunk start is a multiple of `granule`
// elements (callers pass a granule that makes offsets aligned for each binding, and whole work-group blocks),
// and the chunk's work groups fit the grid limits. Zero elements give no chunks.
std::vector<Chunk> chunks(std::uint64_t elements, std::uint64_t maxElementBytes, std::uint64_t granule,
                          const DeviceLimits& limits);

// Least common multiple, for composing granules.
std::uint64_t lcm64(std::uint64_t a, std::uint64_t b);

}  // namespace dm::engine

namespace dm::engine {
// The work-group size for a kernel: `preferred` (a power of two), halved until it fits the device's
// invocation and size limits and `sharedBytesPerInvocation * size` fits its shared memory.
std::uint32_t pickLocalSize(const DeviceLimits& limits, std::uint32_t preferred,
                            std::uint32_t sharedBytesPerInvocation);
}  // namespace dm::engine
