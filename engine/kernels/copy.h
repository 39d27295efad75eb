// GPU wrapper of the copy kernel (shaders/iface/copy.h): the device's practical bandwidth roof. Its reference
// is memcpy. Copies of any size are chunked by the storage-buffer range.
#pragma once
#include <cstdint>

#include "engine/buffer.h"
#include "engine/pipeline.h"

namespace dm::engine {

class Context;

class CopyKernel {
 public:
  explicit CopyKernel(Context& ctx);
  // Copies the first `bytes` (a multiple of 16) of src into dst.
  void run(const Buffer& src, const Buffer& dst, VkDeviceSize bytes);
  double lastGpuNs() const { return lastGpuNs_; }
  std::uint32_t localSize() const { return local_; }

 private:
  Context& ctx_;
  std::uint32_t local_;
  Pipeline pipeline_;
  double lastGpuNs_ = 0;
};

}  // namespace dm::engine
