// A compute pipeline built from embedded SPIR-V, with its descriptor-set layout (set 0, storage buffers
// only) and push-constant range. The kernel declares how each binding is accessed; the recorder uses that to
// place barriers, and checks every dispatch against the binding count and the push-constant size.
#pragma once
#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace dm::engine {

class Context;

enum class Access { Read, Write, ReadWrite };

struct KernelSpec {
  std::string name;
  std::span<const std::uint32_t> spirv;
  std::vector<Access> bindings;  // index = binding number
  std::uint32_t pushBytes = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> specialization;  // (constant id, uint value)
};

class Pipeline {
 public:
  Pipeline(Context& ctx, KernelSpec spec);
  ~Pipeline();
  Pipeline(Pipeline&& o) noexcept;
  Pipeline& operator=(Pipeline&&) = delete;
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  const std::string& name() const { return spec_.name; }
  std::size_t bindingCount() const { return spec_.bindings.size(); }
  Access access(std::size_t binding) const { return spec_.bindings.at(binding); }
  std::uint32_t pushBytes() const { return spec_.pushBytes; }
  VkPipeline handle() const { return pipeline_; }
  VkPipelineLayout layout() const { return layout_; }
  VkDescriptorSetLayout setLayout() const { return setLayout_; }

 private:
  void release();

  Context* ctx_ = nullptr;
  KernelSpec spec_;
  VkDescriptorSetLayout setLayout_ = VK_NULL_HANDLE;
  VkPipelineLayout layout_ = VK_NULL_HANDLE;
  VkPipeline pipeline_ = VK_NULL_HANDLE;
};

}  // namespace dm::engine
