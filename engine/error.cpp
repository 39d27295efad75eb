#include "error.h"

#include <filesystem>

namespace dm::engine {

const char* resultName(VkResult r) {
  switch (r) {
#define DM_CASE(x) \
  case x:          \
    return #x;
    DM_CASE(VK_SUCCESS)
    DM_CASE(VK_NOT_READY)
    DM_CASE(VK_TIMEOUT)
    DM_CASE(VK_INCOMPLETE)
    DM_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    DM_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    DM_CASE(VK_ERROR_INITIALIZATION_FAILED)
    DM_CASE(VK_ERROR_DEVICE_LOST)
    DM_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    DM_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    DM_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    DM_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    DM_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    DM_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    DM_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    DM_CASE(VK_ERROR_FRAGMENTED_POOL)
    DM_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    DM_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    DM_CASE(VK_ERROR_FRAGMENTATION)
    DM_CASE(VK_ERROR_UNKNOWN)
#undef DM_CASE
    default:
      return "VK_RESULT_UNKNOWN";
  }
}

VulkanError::VulkanError(VkResult result, const char* call, const char* file, int line)
    : EngineError(std::string(resultName(result)) + " (" + std::to_string(static_cast<int>(result)) + ") from " + call +
                  " at " + std::filesystem::path(file).filename().string() + ":" + std::to_string(line)),
      result_(result) {}

}  // namespace dm::engine
