// Errors thrown by the engine. The library never exits or aborts: every Vulkan failure becomes a
// VulkanError carrying the VkResult, the call that failed and where; misuse becomes EngineError.
#pragma once
#include <vulkan/vulkan.h>

#include <stdexcept>
#include <string>

namespace dm::engine {

class EngineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class VulkanError : public EngineError {
 public:
  VulkanError(VkResult result, const char* call, const char* file, int line);
  VkResult result() const { return result_; }

 private:
  VkResult result_;
};

const char* resultName(VkResult r);

}  // namespace dm::engine

// Wraps a Vulkan call that returns VkResult; throws VulkanError on anything but VK_SUCCESS.
#define DM_VK(call)                                                                                             \
  do {                                                                                                          \
    VkResult dm_vk_result_ = (call);                                                                            \
    if (dm_vk_result_ != VK_SUCCESS) throw ::dm::engine::VulkanError(dm_vk_result_, #call, __FILE__, __LINE__); \
  } while (0)
