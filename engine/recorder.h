// Records one command buffer of dispatches and copies, submits it and waits. Barriers come from each
// buffer's last access in this recording (read-after-write, write-after-write, write-after-read), not from
// the caller; pending writes are made visible to the host before the fence signals. Every dispatch is checked
// against its pipeline: binding count, push-constant size, binding alignment and range. With timing on, each
// dispatch is bracketed by timestamps; durations are masked by the queue's valid bits and scaled by the
// device's timestamp period.
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "grid.h"

namespace dm::engine {

class Buffer;
class Context;
class Pipeline;

struct Binding {
  const Buffer* buffer = nullptr;
  VkDeviceSize offset = 0;
  VkDeviceSize range = VK_WHOLE_SIZE;  // bytes; VK_WHOLE_SIZE = to the end of the buffer
};

struct KernelTiming {
  std::string label;
  double ns = 0;
};

class Recorder {
 public:
  explicit Recorder(Context& ctx, bool timed = false);
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  template <class Params>
  void dispatch(const Pipeline& p, std::initializer_list<Binding> bindings, const Params& params, GroupGrid grid,
                const std::string& label = {}) {
    dispatchRaw(p, std::span<const Binding>(bindings.begin(), bindings.size()), &params, sizeof(Params), grid, label);
  }
  void dispatchRaw(const Pipeline& p, std::span<const Binding> bindings, const void* push, std::size_t pushBytes,
                   GroupGrid grid, const std::string& label);
  void copy(const Buffer& src, const Buffer& dst, VkDeviceSize bytes, VkDeviceSize srcOffset = 0,
            VkDeviceSize dstOffset = 0);
  void fill(const Buffer& dst, std::uint32_t value);

  void submitAndWait();
  bool timed() const { return queryPool_ != VK_NULL_HANDLE; }
  // After submitAndWait: one entry per timed dispatch, in recording order.
  const std::vector<KernelTiming>& timings() const { return timings_; }
  double gpuNs() const;  // sum of timings()

 private:
  struct State {
    VkPipelineStageFlags writeStage = 0;  // pending write not yet made visible
    VkAccessFlags writeAccess = 0;
    VkPipelineStageFlags readStages = 0;  // reads since the last write
  };
  struct Barrier {
    VkPipelineStageFlags src = 0, dst = 0;
    VkAccessFlags srcAccess = 0, dstAccess = 0;
  };
  void track(VkBuffer buffer, VkPipelineStageFlags stage, bool reads, bool writes, Barrier& b);
  void emit(const Barrier& b);
  void requireOpen(const char* what) const;
  void release();
  VkDescriptorSet allocateSet(const Pipeline& p);

  Context& ctx_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  VkQueryPool queryPool_ = VK_NULL_HANDLE;
  std::uint32_t queriesUsed_ = 0;
  std::vector<std::string> labels_;
  std::vector<VkDescriptorPool> pools_;
  std::uint32_t setsInPool_ = 0;
  std::unordered_map<VkBuffer, State> states_;
  std::vector<KernelTiming> timings_;
  bool submitted_ = false;
};

}  // namespace dm::engine
