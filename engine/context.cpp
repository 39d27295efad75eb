#include "context.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "error.h"

namespace dm::engine {

namespace fs = std::filesystem;

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";
constexpr std::uint32_t kInstanceApi = VK_API_VERSION_1_2;

bool envFlag(const char* name) {
  const char* v = std::getenv(name);
  return v && *v && std::strcmp(v, "0") != 0;
}

std::string envString(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

DeviceKind kindOf(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU:
      return DeviceKind::Discrete;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU:
      return DeviceKind::Integrated;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU:
      return DeviceKind::Virtual;
    case VK_PHYSICAL_DEVICE_TYPE_CPU:
      return DeviceKind::Cpu;
    default:
      return DeviceKind::Other;
  }
}

DeviceInfo describe(VkPhysicalDevice pd, std::uint32_t index) {
  DeviceInfo d;
  d.index = index;
  VkPhysicalDeviceProperties base{};
  vkGetPhysicalDeviceProperties(pd, &base);
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &subgroup;
  if (base.apiVersion >= VK_API_VERSION_1_2) subgroup.pNext = &driver;
  vkGetPhysicalDeviceProperties2(pd, &props);
  const VkPhysicalDeviceLimits& l = base.limits;

  d.name = base.deviceName;
  d.kind = kindOf(base.deviceType);
  d.apiVersion = base.apiVersion;
  d.driverVersion = base.driverVersion;
  d.vendorId = base.vendorID;
  d.deviceId = base.deviceID;
  std::memcpy(d.pipelineCacheUuid.data(), base.pipelineCacheUUID, VK_UUID_SIZE);
  if (base.apiVersion >= VK_API_VERSION_1_2) {
    d.driverName = driver.driverName;
    d.driverInfo = driver.driverInfo;
  }
  DeviceLimits& m = d.limits;
  m.subgroupSize = subgroup.subgroupSize;
  m.maxSharedMemoryBytes = l.maxComputeSharedMemorySize;
  m.deviceStorageBufferRange = m.maxStorageBufferRange = l.maxStorageBufferRange;
  m.minStorageBufferOffsetAlignment = l.minStorageBufferOffsetAlignment;
  for (int i = 0; i < 3; ++i) {
    m.maxWorkGroupCount[i] = l.maxComputeWorkGroupCount[i];
    m.maxWorkGroupSize[i] = l.maxComputeWorkGroupSize[i];
  }
  m.maxWorkGroupInvocations = l.maxComputeWorkGroupInvocations;
  m.maxPushConstantsSize = l.maxPushConstantsSize;
  m.timestampPeriodNs = l.timestampPeriod;
  std::uint32_t loaderVersion = VK_API_VERSION_1_0;
  vkEnumerateInstanceVersion(&loaderVersion);
  if (base.apiVersion >= VK_API_VERSION_1_2 && loaderVersion >= VK_API_VERSION_1_2) {  // the instance is 1.2 too
    VkPhysicalDeviceShaderAtomicInt64Features atomics{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_INT64_FEATURES};
    VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
    features.pNext = &atomics;
    vkGetPhysicalDeviceFeatures2(pd, &features);
    m.bufferInt64Atomics = features.features.shaderInt64 && atomics.shaderBufferInt64Atomics;
  }

  std::uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
  // Prefer a compute-only family (async compute on discrete GPUs), else any with compute.
  for (int pass = 0; pass < 2 && d.computeQueueFamily == UINT32_MAX; ++pass) {
    for (std::uint32_t i = 0; i < n; ++i) {
      const VkQueueFlags f = families[i].queueFlags;
      const bool compute = f & VK_QUEUE_COMPUTE_BIT;
      const bool graphics = f & VK_QUEUE_GRAPHICS_BIT;
      if (compute && (pass == 1 || !graphics)) {
        d.computeQueueFamily = i;
        m.timestampValidBits = l.timestampComputeAndGraphics || !graphics ? families[i].timestampValidBits : 0;
        break;
      }
    }
  }
  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(pd, &mem);
  for (std::uint32_t i = 0; i < mem.memoryHeapCount; ++i)
    if (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      m.deviceLocalBytes = std::max<std::uint64_t>(m.deviceLocalBytes, mem.memoryHeaps[i].size);

  if (base.apiVersion < VK_API_VERSION_1_1) {
    d.unusableReason = "Vulkan " + versionString(base.apiVersion) + " < 1.1";
  } else if (d.computeQueueFamily == UINT32_MAX) {
    d.unusableReason = "no compute queue";
  } else {
    d.usable = true;
  }
  return d;
}

VkInstance makeInstance(bool validation) {
  std::uint32_t loaderVersion = VK_API_VERSION_1_0;
  vkEnumerateInstanceVersion(&loaderVersion);
  if (loaderVersion < VK_API_VERSION_1_1)
    throw EngineError("the Vulkan loader supports only Vulkan " + versionString(loaderVersion) +
                      "; defectmap needs 1.1 or newer");
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "defectmap";
  app.applicationVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  app.pEngineName = "defectmap";
  app.apiVersion = std::min(kInstanceApi, loaderVersion);

  std::vector<const char*> layers, extensions;
  VkValidationFeatureEnableEXT enables[] = {VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT};
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = enables;
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  if (validation) {
    std::uint32_t n = 0;
    vkEnumerateInstanceLayerProperties(&n, nullptr);
    std::vector<VkLayerProperties> available(n);
    vkEnumerateInstanceLayerProperties(&n, available.data());
    const bool found = std::any_of(available.begin(), available.end(), [](const VkLayerProperties& p) {
      return std::strcmp(p.layerName, kValidationLayer) == 0;
    });
    if (!found)
      throw EngineError(std::string("validation was asked for but ") + kValidationLayer +
                        " is not installed (Debian package vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
    extensions.push_back(VK_EXT_VALIDATION_FEATURES_EXTENSION_NAME);
    ci.pNext = &features;
  }
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = static_cast<std::uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<std::uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER)
    throw EngineError(
        "no Vulkan driver is installed (vkCreateInstance: VK_ERROR_INCOMPATIBLE_DRIVER); install "
        "mesa-vulkan-drivers for lavapipe, or use --device ref");
  DM_VK(r);
  return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  std::uint32_t n = 0;
  DM_VK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> pds(n);
  DM_VK(vkEnumeratePhysicalDevices(instance, &n, pds.data()));
  pds.resize(n);
  return pds;
}

VKAPI_ATTR VkBool32 VKAPI_CALL messengerCallback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                 VkDebugUtilsMessageTypeFlagsEXT types,
                                                 const VkDebugUtilsMessengerCallbackDataEXT* data, void* user) {
  MessageSeverity s = MessageSeverity::Info;
  if (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) {
    s = MessageSeverity::Error;
  } else if ((severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) &&
             (types & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT)) {
    s = MessageSeverity::Warning;
  }
  static_cast<Context*>(user)->onMessage(s, data && data->pMessage ? data->pMessage : "(no message)");
  return VK_FALSE;  // never abort the call
}

std::string hex(const std::uint8_t* bytes, std::size_t n) {
  std::string s;
  char buf[3];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", bytes[i]);
    s += buf;
  }
  return s;
}

}  // namespace

std::string defaultCacheDir() {
  if (const std::string d = envString("DEFECTMAP_CACHE_DIR"); !d.empty()) return d;
  if (const std::string x = envString("XDG_CACHE_HOME"); !x.empty()) return x + "/defectmap";
  if (const std::string h = envString("HOME"); !h.empty()) return h + "/.cache/defectmap";
  return "";
}

std::string versionString(std::uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

std::vector<DeviceInfo> Context::enumerate() {
  VkInstance instance = makeInstance(false);
  std::vector<DeviceInfo> out;
  try {
    const auto pds = physicalDevices(instance);
    for (std::uint32_t i = 0; i < pds.size(); ++i) out.push_back(describe(pds[i], i));
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
  vkDestroyInstance(instance, nullptr);
  return out;
}

Context::Context(const ContextOptions& options) {
  validation_ = options.validation.value_or(envFlag("DEFECTMAP_VALIDATION"));
  try {
    createInstance(validation_);
    const auto pds = physicalDevices(instance_);
    std::vector<DeviceInfo> infos;
    std::vector<DeviceCandidate> candidates;
    for (std::uint32_t i = 0; i < pds.size(); ++i) {
      infos.push_back(describe(pds[i], i));
      candidates.push_back({infos.back().name, infos.back().kind, infos.back().usable, infos.back().unusableReason});
    }
    std::string spec = options.device.empty() ? envString("DEFECTMAP_DEVICE") : options.device;
    if (spec.empty()) spec = "auto";
    const DeviceChoice choice = chooseDevice(candidates, spec);
    physical_ = pds[choice.index];
    info_ = infos[choice.index];
    choiceReason_ = choice.reason;
    std::uint64_t cap = options.maxBindingBytes;
    if (cap == 0 && !envString("DEFECTMAP_MAX_BINDING_BYTES").empty())
      cap = std::strtoull(envString("DEFECTMAP_MAX_BINDING_BYTES").c_str(), nullptr, 10);
    if (cap > 0) info_.limits.maxStorageBufferRange = std::min(cap, info_.limits.deviceStorageBufferRange);
    if (options.maxGroupsX > 0)
      info_.limits.maxWorkGroupCount[0] = std::min(options.maxGroupsX, info_.limits.maxWorkGroupCount[0]);
    forceStaging_ = options.forceStaging || envFlag("DEFECTMAP_FORCE_STAGING");
    if (options.noInt64Atomics || envFlag("DEFECTMAP_NO_INT64_ATOMICS")) info_.limits.bufferInt64Atomics = false;
    spdlog::info("vulkan device: {}", choiceReason_);
    createDevice();
    loadPipelineCache(options.cacheDir.value_or(defaultCacheDir()));
  } catch (...) {
    release();
    throw;
  }
}

Context::~Context() { release(); }

void Context::release() {
  if (device_) {
    vkDeviceWaitIdle(device_);
    if (pipelineCache_) {
      try {
        savePipelineCache();
      } catch (const std::exception& e) {
        spdlog::warn("pipeline cache not saved: {}", e.what());
      }
      vkDestroyPipelineCache(device_, pipelineCache_, nullptr);
      pipelineCache_ = VK_NULL_HANDLE;
    }
    if (commandPool_) vkDestroyCommandPool(device_, commandPool_, nullptr);
    commandPool_ = VK_NULL_HANDLE;
    vkDestroyDevice(device_, nullptr);
    device_ = VK_NULL_HANDLE;
  }
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
    messenger_ = VK_NULL_HANDLE;
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
  instance_ = VK_NULL_HANDLE;
}

void Context::createInstance(bool validation) {
  instance_ = makeInstance(validation);
  if (!validation) return;
  VkDebugUtilsMessengerCreateInfoEXT ci{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  ci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  ci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  ci.pfnUserCallback = messengerCallback;
  ci.pUserData = this;
  auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
      vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
  if (!create) throw EngineError("validation: vkCreateDebugUtilsMessengerEXT is not available");
  DM_VK(create(instance_, &ci, nullptr, &messenger_));
}

void Context::createDevice() {
  const float priority = 1.0f;
  VkDeviceQueueCreateInfo q{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  q.queueFamilyIndex = info_.computeQueueFamily;
  q.queueCount = 1;
  q.pQueuePriorities = &priority;
  VkDeviceCreateInfo ci{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  ci.queueCreateInfoCount = 1;
  ci.pQueueCreateInfos = &q;
  VkPhysicalDeviceShaderAtomicInt64Features atomics{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_ATOMIC_INT64_FEATURES};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  if (info_.limits.bufferInt64Atomics) {  // depth_warp's one-pass z-buffer
    features.features.shaderInt64 = VK_TRUE;
    atomics.shaderBufferInt64Atomics = VK_TRUE;
    features.pNext = &atomics;
    ci.pNext = &features;
  }
  DM_VK(vkCreateDevice(physical_, &ci, nullptr, &device_));
  vkGetDeviceQueue(device_, info_.computeQueueFamily, 0, &queue_);
  vkGetPhysicalDeviceMemoryProperties(physical_, &memory_);
  VkCommandPoolCreateInfo pool{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pool.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pool.queueFamilyIndex = info_.computeQueueFamily;
  DM_VK(vkCreateCommandPool(device_, &pool, nullptr, &commandPool_));
}

std::uint32_t Context::memoryType(std::uint32_t bits, VkMemoryPropertyFlags required,
                                  VkMemoryPropertyFlags preferred) const {
  std::uint32_t best = UINT32_MAX;
  int bestScore = -1;
  for (std::uint32_t i = 0; i < memory_.memoryTypeCount; ++i) {
    const VkMemoryPropertyFlags f = memory_.memoryTypes[i].propertyFlags;
    if (!(bits & (1u << i)) || (f & required) != required) continue;
    const int score = __builtin_popcount(f & preferred);
    if (score > bestScore) {
      best = i;
      bestScore = score;
    }
  }
  if (best == UINT32_MAX)
    throw EngineError("no memory type with flags 0x" + hex(reinterpret_cast<const std::uint8_t*>(&required), 4) +
                      " on " + info_.name);
  return best;
}

VkMemoryPropertyFlags Context::memoryTypeFlags(std::uint32_t type) const {
  return memory_.memoryTypes[type].propertyFlags;
}

void Context::onMessage(MessageSeverity severity, const std::string& text) {
  if (severity == MessageSeverity::Error) {
    ++errors_;
    spdlog::error("vulkan validation: {}", text);
  } else if (severity == MessageSeverity::Warning) {
    ++warnings_;
    spdlog::warn("vulkan validation: {}", text);
  } else {
    spdlog::debug("vulkan: {}", text);
  }
  if (sink_) sink_(severity, text);
}

void Context::loadPipelineCache(const std::string& dir) {
  std::vector<char> data;
  if (!dir.empty()) {
    char name[96];
    std::snprintf(name, sizeof name, "pipelines-%04x-%04x-%08x-", info_.vendorId, info_.deviceId, info_.driverVersion);
    cachePath_ = (fs::path(dir) / (name + hex(info_.pipelineCacheUuid.data(), VK_UUID_SIZE) + ".bin")).string();
    std::ifstream in(cachePath_, std::ios::binary);
    if (in) data.assign(std::istreambuf_iterator<char>(in), {});
    // Header (Vulkan spec, VkPipelineCacheHeaderVersionOne): length, version, vendor, device, UUID.
    struct Header {
      std::uint32_t length, version, vendor, device;
      std::uint8_t uuid[VK_UUID_SIZE];
    } h{};
    if (data.size() >= sizeof h) std::memcpy(&h, data.data(), sizeof h);
    const bool match = data.size() >= sizeof h && h.version == VK_PIPELINE_CACHE_HEADER_VERSION_ONE &&
                       h.vendor == info_.vendorId && h.device == info_.deviceId &&
                       std::memcmp(h.uuid, info_.pipelineCacheUuid.data(), VK_UUID_SIZE) == 0;
    if (!data.empty() && !match) {
      spdlog::warn("pipeline cache {} does not match this device or driver; starting empty", cachePath_);
      data.clear();
    }
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  ci.initialDataSize = data.size();
  ci.pInitialData = data.empty() ? nullptr : data.data();
  DM_VK(vkCreatePipelineCache(device_, &ci, nullptr, &pipelineCache_));
  cacheBytesLoaded_ = data.size();
  if (!data.empty()) spdlog::debug("pipeline cache: {} bytes from {}", data.size(), cachePath_);
}

void Context::savePipelineCache() {
  if (cachePath_.empty() || !pipelineCache_) return;
  std::size_t size = 0;
  DM_VK(vkGetPipelineCacheData(device_, pipelineCache_, &size, nullptr));
  std::vector<char> data(size);
  DM_VK(vkGetPipelineCacheData(device_, pipelineCache_, &size, data.data()));
  std::error_code ec;
  fs::create_directories(fs::path(cachePath_).parent_path(), ec);
  const std::string tmp = cachePath_ + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw EngineError("cannot write pipeline cache " + tmp);
    out.write(data.data(), static_cast<std::streamsize>(size));
    if (!out) throw EngineError("cannot write pipeline cache " + tmp);
  }
  fs::rename(tmp, cachePath_, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw EngineError("cannot rename pipeline cache into " + cachePath_);
  }
}

}  // namespace dm::engine
