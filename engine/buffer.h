// A storage buffer with its own memory: move-only, one owner. Three kinds:
//   Device    device-local, storage + transfer; mapped as well when that memory is host-visible and
//             coherent (lavapipe, resizable-BAR GPUs), so uploads skip the staging copy
//   Upload    host-visible coherent, transfer source (staging)
//   Readback  host-visible (cached when available) coherent, transfer destination
// A buffer may be larger than the device's storage-buffer range; kernels bind ranges of it (see grid.h).
#pragma once
#include <vulkan/vulkan.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

namespace dm::engine {

class Context;

enum class MemoryKind { Device, Upload, Readback };

class Buffer {
 public:
  Buffer() = default;
  Buffer(Context& ctx, VkDeviceSize bytes, MemoryKind kind, std::string name = "");
  ~Buffer();
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  VkBuffer handle() const { return buffer_; }
  VkDeviceSize size() const { return size_; }
  MemoryKind kind() const { return kind_; }
  const std::string& name() const { return name_; }
  bool mapped() const { return mapped_ != nullptr; }
  explicit operator bool() const { return buffer_ != VK_NULL_HANDLE; }

  // Typed view of the mapped memory; throws EngineError when the buffer is not host-visible or the size
  // is not a whole number of T.
  template <class T>
  std::span<T> map() {
    return {static_cast<T*>(mappedBytes(sizeof(T))), static_cast<std::size_t>(size_ / sizeof(T))};
  }

 private:
  void* mappedBytes(std::size_t elementSize) const;
  void release();

  Context* ctx_ = nullptr;
  VkBuffer buffer_ = VK_NULL_HANDLE;
  VkDeviceMemory memory_ = VK_NULL_HANDLE;
  VkDeviceSize size_ = 0;
  MemoryKind kind_ = MemoryKind::Device;
  void* mapped_ = nullptr;
  std::string name_;
};

// Copy host bytes into a buffer at `offset` (directly when mapped, else through staging in slices) and
// back. Both wait for completion.
void upload(Context& ctx, Buffer& dst, const void* data, std::size_t bytes, VkDeviceSize offset = 0);
void download(Context& ctx, const Buffer& src, void* data, std::size_t bytes, VkDeviceSize offset = 0);

template <class T>
Buffer deviceBufferFrom(Context& ctx, std::span<const T> data, const std::string& name) {
  Buffer b(ctx, std::max<VkDeviceSize>(data.size_bytes(), 16), MemoryKind::Device, name);
  if (!data.empty()) upload(ctx, b, data.data(), data.size_bytes());
  return b;
}

}  // namespace dm::engine
