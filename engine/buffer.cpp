#include "buffer.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include "context.h"
#include "error.h"
#include "recorder.h"

namespace dm::engine {

Buffer::Buffer(Context& ctx, VkDeviceSize bytes, MemoryKind kind, std::string name)
    : ctx_(&ctx), size_(bytes), kind_(kind), name_(std::move(name)) {
  if (bytes == 0) throw EngineError("buffer '" + name_ + "': size 0");
  VkBufferCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  ci.size = bytes;
  ci.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  ci.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  DM_VK(vkCreateBuffer(ctx.device(), &ci, nullptr, &buffer_));
  try {
    VkMemoryRequirements req{};
    vkGetBufferMemoryRequirements(ctx.device(), buffer_, &req);
    const VkMemoryPropertyFlags visible = VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    std::uint32_t type = 0;
    switch (kind) {
      case MemoryKind::Device:
        type = ctx.memoryType(req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT, visible);
        break;
      case MemoryKind::Upload:
        type = ctx.memoryType(req.memoryTypeBits, visible, 0);
        break;
      case MemoryKind::Readback:
        type = ctx.memoryType(req.memoryTypeBits, visible, VK_MEMORY_PROPERTY_HOST_CACHED_BIT);
        break;
    }
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = type;
    DM_VK(vkAllocateMemory(ctx.device(), &ai, nullptr, &memory_));
    DM_VK(vkBindBufferMemory(ctx.device(), buffer_, memory_, 0));
    const bool mapDevice = kind != MemoryKind::Device || !ctx.forceStaging();
    if (mapDevice && (ctx.memoryTypeFlags(type) & visible) == visible)
      DM_VK(vkMapMemory(ctx.device(), memory_, 0, VK_WHOLE_SIZE, 0, &mapped_));
  } catch (...) {
    release();
    throw;
  }
}

Buffer::~Buffer() { release(); }

Buffer::Buffer(Buffer&& o) noexcept
    : ctx_(std::exchange(o.ctx_, nullptr)),
      buffer_(std::exchange(o.buffer_, VK_NULL_HANDLE)),
      memory_(std::exchange(o.memory_, VK_NULL_HANDLE)),
      size_(std::exchange(o.size_, 0)),
      kind_(o.kind_),
      mapped_(std::exchange(o.mapped_, nullptr)),
      name_(std::move(o.name_)) {}

Buffer& Buffer::operator=(Buffer&& o) noexcept {
  if (this != &o) {
    release();
    ctx_ = std::exchange(o.ctx_, nullptr);
    buffer_ = std::exchange(o.buffer_, VK_NULL_HANDLE);
    memory_ = std::exchange(o.memory_, VK_NULL_HANDLE);
    size_ = std::exchange(o.size_, 0);
    kind_ = o.kind_;
    mapped_ = std::exchange(o.mapped_, nullptr);
    name_ = std::move(o.name_);
  }
  return *this;
}

void Buffer::release() {
  if (!ctx_) return;
  if (buffer_) vkDestroyBuffer(ctx_->device(), buffer_, nullptr);
  if (memory_) vkFreeMemory(ctx_->device(), memory_, nullptr);  // unmaps implicitly
  buffer_ = VK_NULL_HANDLE;
  memory_ = VK_NULL_HANDLE;
  mapped_ = nullptr;
}

void* Buffer::mappedBytes(std::size_t elementSize) const {
  if (!mapped_) throw EngineError("buffer '" + name_ + "' is not host-visible; use upload()/download()");
  if (size_ % elementSize != 0)
    throw EngineError("buffer '" + name_ + "': " + std::to_string(size_) + " bytes is not a whole number of " +
                      std::to_string(elementSize) + "-byte elements");
  return mapped_;
}

namespace {

constexpr VkDeviceSize kStagingSlice = 64ull << 20;

void checkRange(const Buffer& b, std::size_t bytes, VkDeviceSize offset, const char* what) {
  if (offset + bytes > b.size())
    throw EngineError(std::string(what) + " of " + std::to_string(bytes) + " bytes at offset " +
                      std::to_string(offset) + " overruns buffer '" + b.name() + "' of " + std::to_string(b.size()));
}

}  // namespace

void upload(Context& ctx, Buffer& dst, const void* data, std::size_t bytes, VkDeviceSize offset) {
  checkRange(dst, bytes, offset, "upload");
  if (bytes == 0) return;
  if (dst.mapped()) {
    std::memcpy(static_cast<char*>(dst.map<char>().data()) + offset, data, bytes);
    return;
  }
  Buffer staging(ctx, std::min<VkDeviceSize>(bytes, kStagingSlice), MemoryKind::Upload, "staging-up");
  for (std::size_t done = 0; done < bytes;) {
    const std::size_t n = std::min<std::size_t>(bytes - done, staging.size());
    std::memcpy(staging.map<char>().data(), static_cast<const char*>(data) + done, n);
    Recorder rec(ctx);
    rec.copy(staging, dst, n, 0, offset + done);
    rec.submitAndWait();
    done += n;
  }
}

void download(Context& ctx, const Buffer& src, void* data, std::size_t bytes, VkDeviceSize offset) {
  checkRange(src, bytes, offset, "download");
  if (bytes == 0) return;
  if (src.mapped()) {
    std::memcpy(data, const_cast<Buffer&>(src).map<char>().data() + offset, bytes);
    return;
  }
  Buffer staging(ctx, std::min<VkDeviceSize>(bytes, kStagingSlice), MemoryKind::Readback, "staging-down");
  for (std::size_t done = 0; done < bytes;) {
    const std::size_t n = std::min<std::size_t>(bytes - done, staging.size());
    Recorder rec(ctx);
    rec.copy(src, staging, n, offset + done, 0);
    rec.submitAndWait();
    std::memcpy(static_cast<char*>(data) + done, staging.map<char>().data(), n);
    done += n;
  }
}

}  // namespace dm::engine
