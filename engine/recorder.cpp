#include "recorder.h"

#include <spdlog/spdlog.h>

#include "buffer.h"
#include "context.h"
#include "error.h"
#include "pipeline.h"

namespace dm::engine {

namespace {
constexpr std::uint32_t kMaxQueries = 512;  // two per timed dispatch
constexpr std::uint32_t kSetsPerPool = 64;
constexpr std::uint32_t kDescriptorsPerPool = kSetsPerPool * 8;
}  // namespace

Recorder::Recorder(Context& ctx, bool timed) : ctx_(ctx) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx.commandPool();
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  DM_VK(vkAllocateCommandBuffers(ctx.device(), &ai, &cmd_));
  try {
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    DM_VK(vkCreateFence(ctx.device(), &fi, nullptr, &fence_));
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    DM_VK(vkBeginCommandBuffer(cmd_, &bi));
    if (timed && ctx.limits().timestampValidBits > 0) {
      VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
      qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
      qi.queryCount = kMaxQueries;
      DM_VK(vkCreateQueryPool(ctx.device(), &qi, nullptr, &queryPool_));
      vkCmdResetQueryPool(cmd_, queryPool_, 0, kMaxQueries);
    }
  } catch (...) {
    release();
    throw;
  }
}

Recorder::~Recorder() { release(); }

void Recorder::release() {
  VkDevice dev = ctx_.device();
  if (queryPool_) vkDestroyQueryPool(dev, queryPool_, nullptr);
  for (VkDescriptorPool p : pools_) vkDestroyDescriptorPool(dev, p, nullptr);
  if (fence_) vkDestroyFence(dev, fence_, nullptr);
  if (cmd_) vkFreeCommandBuffers(dev, ctx_.commandPool(), 1, &cmd_);
  queryPool_ = VK_NULL_HANDLE;
  pools_.clear();
  fence_ = VK_NULL_HANDLE;
  cmd_ = VK_NULL_HANDLE;
}

void Recorder::requireOpen(const char* what) const {
  if (submitted_) throw EngineError(std::string("recorder: ") + what + " after submitAndWait()");
}

void Recorder::track(VkBuffer buffer, VkPipelineStageFlags stage, bool reads, bool writes, Barrier& b) {
  State& s = states_[buffer];
  const VkAccessFlags readAccess =
      stage == VK_PIPELINE_STAGE_TRANSFER_BIT ? VK_ACCESS_TRANSFER_READ_BIT : VK_ACCESS_SHADER_READ_BIT;
  const VkAccessFlags writeAccess =
      stage == VK_PIPELINE_STAGE_TRANSFER_BIT ? VK_ACCESS_TRANSFER_WRITE_BIT : VK_ACCESS_SHADER_WRITE_BIT;
  if (s.writeStage) {  // read-after-write or write-after-write: memory dependency
    b.src |= s.writeStage;
    b.srcAccess |= s.writeAccess;
    b.dst |= stage;
    b.dstAccess |= (reads ? readAccess : 0) | (writes ? writeAccess : 0);
    s.writeStage = 0;
    s.writeAccess = 0;
  } else if (writes && s.readStages) {  // write-after-read: execution dependency
    b.src |= s.readStages;
    b.dst |= stage;
  }
  if (writes) {
    s.writeStage = stage;
    s.writeAccess = writeAccess;
    s.readStages = 0;
  } else if (reads) {
    s.readStages |= stage;
  }
}

void Recorder::emit(const Barrier& b) {
  if (!b.src) return;
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = b.srcAccess;
  mb.dstAccessMask = b.dstAccess;
  vkCmdPipelineBarrier(cmd_, b.src, b.dst, 0, 1, &mb, 0, nullptr, 0, nullptr);
}

VkDescriptorSet Recorder::allocateSet(const Pipeline& p) {
  if (pools_.empty() || setsInPool_ == kSetsPerPool) {
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, kDescriptorsPerPool};
    VkDescriptorPoolCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
    ci.maxSets = kSetsPerPool;
    ci.poolSizeCount = 1;
    ci.pPoolSizes = &size;
    VkDescriptorPool pool = VK_NULL_HANDLE;
    DM_VK(vkCreateDescriptorPool(ctx_.device(), &ci, nullptr, &pool));
    pools_.push_back(pool);
    setsInPool_ = 0;
  }
  VkDescriptorSetLayout layout = p.setLayout();
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pools_.back();
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  DM_VK(vkAllocateDescriptorSets(ctx_.device(), &ai, &set));
  ++setsInPool_;
  return set;
}

void Recorder::dispatchRaw(const Pipeline& p, std::span<const Binding> bindings, const void* push,
                           std::size_t pushBytes, GroupGrid grid, const std::string& label) {
  requireOpen("dispatch");
  const std::string who = "kernel " + p.name() + ": ";
  if (bindings.size() != p.bindingCount())
    throw EngineError(who + "dispatch with " + std::to_string(bindings.size()) + " bindings, the pipeline declares " +
                      std::to_string(p.bindingCount()));
  if (pushBytes != p.pushBytes())
    throw EngineError(who + "dispatch with " + std::to_string(pushBytes) +
                      " bytes of parameters, the pipeline declares " + std::to_string(p.pushBytes()));
  if (bindings.size() > 8) throw EngineError(who + "more than 8 bindings");
  const DeviceLimits& lim = ctx_.limits();
  std::vector<VkDescriptorBufferInfo> infos(bindings.size());
  Barrier barrier;
  for (std::size_t i = 0; i < bindings.size(); ++i) {
    const Binding& b = bindings[i];
    if (!b.buffer || !*b.buffer) throw EngineError(who + "binding " + std::to_string(i) + " has no buffer");
    const VkDeviceSize range = b.range == VK_WHOLE_SIZE ? b.buffer->size() - b.offset : b.range;
    if (b.offset % lim.minStorageBufferOffsetAlignment != 0)
      throw EngineError(who + "binding " + std::to_string(i) + " offset " + std::to_string(b.offset) +
                        " is not a multiple of the device's storage offset alignment " +
                        std::to_string(lim.minStorageBufferOffsetAlignment));
    if (b.offset + range > b.buffer->size() || range == 0)
      throw EngineError(who + "binding " + std::to_string(i) + " range overruns buffer '" + b.buffer->name() + "'");
    if (range > lim.maxStorageBufferRange)
      throw EngineError(who + "binding " + std::to_string(i) + " spans " + std::to_string(range) +
                        " bytes, above the storage-buffer range " + std::to_string(lim.maxStorageBufferRange) +
                        " (chunk the dispatch)");
    infos[i] = {b.buffer->handle(), b.offset, range};
    const Access a = p.access(i);
    track(b.buffer->handle(), VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, a != Access::Write, a != Access::Read, barrier);
  }
  if (grid.total == 0) return;
  emit(barrier);

  VkDescriptorSet set = allocateSet(p);
  std::vector<VkWriteDescriptorSet> writes(bindings.size());
  for (std::size_t i = 0; i < bindings.size(); ++i) {
    writes[i] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
    writes[i].dstSet = set;
    writes[i].dstBinding = static_cast<std::uint32_t>(i);
    writes[i].descriptorCount = 1;
    writes[i].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    writes[i].pBufferInfo = &infos[i];
  }
  vkUpdateDescriptorSets(ctx_.device(), static_cast<std::uint32_t>(writes.size()), writes.data(), 0, nullptr);
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.handle());
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, p.layout(), 0, 1, &set, 0, nullptr);
  if (pushBytes)
    vkCmdPushConstants(cmd_, p.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, static_cast<std::uint32_t>(pushBytes), push);
  const bool time = queryPool_ && queriesUsed_ + 2 <= kMaxQueries;
  if (time) vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queryPool_, queriesUsed_);
  vkCmdDispatch(cmd_, grid.x, grid.y, 1);
  if (time) {
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queryPool_, queriesUsed_ + 1);
    queriesUsed_ += 2;
    labels_.push_back(label.empty() ? p.name() : label);
  }
}

void Recorder::copy(const Buffer& src, const Buffer& dst, VkDeviceSize bytes, VkDeviceSize srcOffset,
                    VkDeviceSize dstOffset) {
  requireOpen("copy");
  if (srcOffset + bytes > src.size() || dstOffset + bytes > dst.size())
    throw EngineError("copy of " + std::to_string(bytes) + " bytes overruns '" + src.name() + "' or '" + dst.name() +
                      "'");
  if (bytes == 0) return;
  Barrier b;
  track(src.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, true, false, b);
  track(dst.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, false, true, b);
  emit(b);
  VkBufferCopy region{srcOffset, dstOffset, bytes};
  vkCmdCopyBuffer(cmd_, src.handle(), dst.handle(), 1, &region);
}

void Recorder::fill(const Buffer& dst, std::uint32_t value) {
  requireOpen("fill");
  Barrier b;
  track(dst.handle(), VK_PIPELINE_STAGE_TRANSFER_BIT, false, true, b);
  emit(b);
  vkCmdFillBuffer(cmd_, dst.handle(), 0, VK_WHOLE_SIZE, value);
}

void Recorder::submitAndWait() {
  requireOpen("submitAndWait");
  // Make every pending device write visible to the host (readback through mapped memory).
  Barrier host;
  for (auto& [buffer, s] : states_) {
    if (!s.writeStage) continue;
    host.src |= s.writeStage;
    host.srcAccess |= s.writeAccess;
    s = State{};
  }
  host.dst = VK_PIPELINE_STAGE_HOST_BIT;
  host.dstAccess = VK_ACCESS_HOST_READ_BIT;
  emit(host);
  DM_VK(vkEndCommandBuffer(cmd_));
  submitted_ = true;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd_;
  DM_VK(vkQueueSubmit(ctx_.queue(), 1, &si, fence_));
  DM_VK(vkWaitForFences(ctx_.device(), 1, &fence_, VK_TRUE, UINT64_MAX));
  if (queryPool_ && queriesUsed_) {
    std::vector<std::uint64_t> ticks(queriesUsed_);
    DM_VK(vkGetQueryPoolResults(ctx_.device(), queryPool_, 0, queriesUsed_, ticks.size() * sizeof(std::uint64_t),
                                ticks.data(), sizeof(std::uint64_t),
                                VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
    const std::uint32_t bits = ctx_.limits().timestampValidBits;
    const std::uint64_t mask = bits >= 64 ? ~0ull : ((1ull << bits) - 1);
    for (std::uint32_t i = 0; i < queriesUsed_ / 2; ++i) {
      const std::uint64_t delta = ((ticks[2 * i + 1] & mask) - (ticks[2 * i] & mask)) & mask;  // survives wrap
      timings_.push_back({labels_[i], static_cast<double>(delta) * ctx_.limits().timestampPeriodNs});
    }
  }
}

double Recorder::gpuNs() const {
  double t = 0;
  for (const auto& k : timings_) t += k.ns;
  return t;
}

}  // namespace dm::engine
