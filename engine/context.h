// The Vulkan instance and the one device a run computes on, with the device's limits, the validation
// messenger and the on-disk pipeline cache. Single-threaded: one Context is used from one thread.
// Environment:
//   DEFECTMAP_DEVICE        device spec when ContextOptions::device is empty (see device_choice.h)
//   DEFECTMAP_VALIDATION=1  enable the Khronos validation layer (with synchronization validation)
//   DEFECTMAP_MAX_BINDING_BYTES=N  pretend the device's storage-buffer range is N bytes, so a large GPU
//                           takes the chunked path a small device takes (tests use it)
//   DEFECTMAP_FORCE_STAGING=1  never map device-local memory: uploads go through staging buffers
//   DEFECTMAP_NO_INT64_ATOMICS=1  do not use 64-bit buffer atomics even where the device has them, so a
//                           device without them is served the path it takes (tests use it)
//   DEFECTMAP_CACHE_DIR     where pipeline caches live (default $XDG_CACHE_HOME/defectmap or ~/.cache/defectmap)
#pragma once
#include <vulkan/vulkan.h>

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "device_choice.h"

namespace dm::engine {

struct DeviceLimits {
  std::uint32_t subgroupSize = 0;
  std::uint32_t maxSharedMemoryBytes = 0;      // maxComputeSharedMemorySize
  std::uint64_t maxStorageBufferRange = 0;     // bytes one storage binding may span (after any override)
  std::uint64_t deviceStorageBufferRange = 0;  // what the device itself reports
  std::uint64_t minStorageBufferOffsetAlignment = 0;
  std::array<std::uint32_t, 3> maxWorkGroupCount{};
  std::array<std::uint32_t, 3> maxWorkGroupSize{};
  std::uint32_t maxWorkGroupInvocations = 0;
  std::uint32_t maxPushConstantsSize = 0;
  double timestampPeriodNs = 0;          // nanoseconds per timestamp tick
  std::uint32_t timestampValidBits = 0;  // of the compute queue; 0 = no timestamps
  std::uint64_t deviceLocalBytes = 0;    // largest device-local heap
  bool bufferInt64Atomics = false;       // shaderInt64 and shaderBufferInt64Atomics (enabled when present)
};

struct DeviceInfo {
  std::uint32_t index = 0;
  std::string name;
  DeviceKind kind = DeviceKind::Other;
  std::string driverName;  // VkPhysicalDeviceDriverProperties, e.g. "llvmpipe"
  std::string driverInfo;  // e.g. "Mesa 25.0.7"
  std::uint32_t apiVersion = 0;
  std::uint32_t driverVersion = 0;
  std::uint32_t vendorId = 0;
  std::uint32_t deviceId = 0;
  std::array<std::uint8_t, VK_UUID_SIZE> pipelineCacheUuid{};
  std::uint32_t computeQueueFamily = UINT32_MAX;
  bool usable = false;
  std::string unusableReason;
  DeviceLimits limits;
};

std::string versionString(std::uint32_t apiVersion);

enum class MessageSeverity { Info, Warning, Error };
// Receives every validation message (after it is counted). Tests install one that fails the running test.
using ValidationSink = std::function<void(MessageSeverity, const std::string&)>;

struct ContextOptions {
  std::string device;                   // empty: DEFECTMAP_DEVICE, else "auto"
  std::optional<bool> validation;       // empty: DEFECTMAP_VALIDATION
  std::optional<std::string> cacheDir;  // empty: see DEFECTMAP_CACHE_DIR; "" disables the cache
  std::uint64_t maxBindingBytes = 0;    // 0: DEFECTMAP_MAX_BINDING_BYTES, else the device's range
  std::uint32_t maxGroupsX = 0;         // 0: the device's maxComputeWorkGroupCount[0] (tests lower it)
  bool forceStaging = false;            // also DEFECTMAP_FORCE_STAGING=1: never map device-local memory,
                                        // as on a discrete GPU without resizable BAR
  bool noInt64Atomics = false;          // also DEFECTMAP_NO_INT64_ATOMICS=1
};

// The folder for caches (pipelines, the auto device decision): DEFECTMAP_CACHE_DIR, else
// $XDG_CACHE_HOME/defectmap, else ~/.cache/defectmap; "" when none can be named.
std::string defaultCacheDir();

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Every physical device of the Vulkan implementation, without creating a device. Throws EngineError
  // with a clear message when no Vulkan driver is present.
  static std::vector<DeviceInfo> enumerate();

  const DeviceInfo& info() const { return info_; }
  const DeviceLimits& limits() const { return info_.limits; }
  const std::string& choiceReason() const { return choiceReason_; }
  bool validationEnabled() const { return validation_; }
  bool forceStaging() const { return forceStaging_; }

  VkInstance instance() const { return instance_; }
  VkPhysicalDevice physicalDevice() const { return physical_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  std::uint32_t queueFamily() const { return info_.computeQueueFamily; }
  VkCommandPool commandPool() const { return commandPool_; }

  // Memory type index with all of `required` flags (and as many of `preferred` as possible) among `bits`.
  std::uint32_t memoryType(std::uint32_t bits, VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred) const;
  VkMemoryPropertyFlags memoryTypeFlags(std::uint32_t type) const;

  // Validation messages seen since the context was made (or since resetValidationCounts()).
  std::uint32_t validationErrors() const { return errors_; }
  std::uint32_t validationWarnings() const { return warnings_; }
  void resetValidationCounts() { errors_ = warnings_ = 0; }
  void setValidationSink(ValidationSink sink) { sink_ = std::move(sink); }

  // Pipeline cache: loaded at construction from a file keyed by vendor, device, driver version and the
  // cache UUID; saved (atomically) by savePipelineCache() and at destruction.
  VkPipelineCache pipelineCache() const { return pipelineCache_; }
  const std::string& pipelineCachePath() const { return cachePath_; }
  std::size_t pipelineCacheBytesLoaded() const { return cacheBytesLoaded_; }
  void savePipelineCache();

  void onMessage(MessageSeverity severity, const std::string& text);  // called by the messenger

 private:
  void createInstance(bool validation);
  void createDevice();
  void loadPipelineCache(const std::string& dir);
  void release();  // frees every handle; safe on a partly built context

  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool commandPool_ = VK_NULL_HANDLE;
  VkPipelineCache pipelineCache_ = VK_NULL_HANDLE;
  VkPhysicalDeviceMemoryProperties memory_{};
  DeviceInfo info_;
  std::string choiceReason_;
  std::string cachePath_;
  std::size_t cacheBytesLoaded_ = 0;
  bool validation_ = false;
  bool forceStaging_ = false;
  std::uint32_t errors_ = 0;
  std::uint32_t warnings_ = 0;
  ValidationSink sink_;
};

}  // namespace dm::engine
