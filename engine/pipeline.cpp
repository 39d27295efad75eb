#include "pipeline.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "context.h"
#include "error.h"

namespace dm::engine {

Pipeline::Pipeline(Context& ctx, KernelSpec spec) : ctx_(&ctx), spec_(std::move(spec)) {
  if (spec_.pushBytes > ctx.limits().maxPushConstantsSize)
    throw EngineError("kernel " + spec_.name + ": push constants of " + std::to_string(spec_.pushBytes) +
                      " bytes exceed the device's " + std::to_string(ctx.limits().maxPushConstantsSize));
  VkShaderModule module = VK_NULL_HANDLE;
  try {
    std::vector<VkDescriptorSetLayoutBinding> bindings;
    for (std::uint32_t i = 0; i < spec_.bindings.size(); ++i)
      bindings.push_back({i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr});
    VkDescriptorSetLayoutCreateInfo sl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
    sl.bindingCount = static_cast<std::uint32_t>(bindings.size());
    sl.pBindings = bindings.data();
    DM_VK(vkCreateDescriptorSetLayout(ctx.device(), &sl, nullptr, &setLayout_));

    VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, spec_.pushBytes};
    VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
    pl.setLayoutCount = 1;
    pl.pSetLayouts = &setLayout_;
    pl.pushConstantRangeCount = spec_.pushBytes ? 1 : 0;
    pl.pPushConstantRanges = &push;
    DM_VK(vkCreatePipelineLayout(ctx.device(), &pl, nullptr, &layout_));

    VkShaderModuleCreateInfo sm{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
    sm.codeSize = spec_.spirv.size_bytes();
    sm.pCode = spec_.spirv.data();
    DM_VK(vkCreateShaderModule(ctx.device(), &sm, nullptr, &module));

    std::vector<VkSpecializationMapEntry> entries;
    std::vector<std::uint32_t> values;
    for (const auto& [id, value] : spec_.specialization) {
      entries.push_back({id, static_cast<std::uint32_t>(values.size() * sizeof(std::uint32_t)), sizeof(std::uint32_t)});
      values.push_back(value);
    }
    VkSpecializationInfo si{static_cast<std::uint32_t>(entries.size()), entries.data(),
                            values.size() * sizeof(std::uint32_t), values.data()};
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = entries.empty() ? nullptr : &si;
    ci.layout = layout_;
    const auto t0 = std::chrono::steady_clock::now();
    DM_VK(vkCreateComputePipelines(ctx.device(), ctx.pipelineCache(), 1, &ci, nullptr, &pipeline_));
    spdlog::debug("pipeline {} built in {:.1f} ms", spec_.name,
                  std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  } catch (...) {
    if (module) vkDestroyShaderModule(ctx.device(), module, nullptr);
    release();
    throw;
  }
  vkDestroyShaderModule(ctx.device(), module, nullptr);
}

Pipeline::Pipeline(Pipeline&& o) noexcept
    : ctx_(std::exchange(o.ctx_, nullptr)),
      spec_(std::move(o.spec_)),
      setLayout_(std::exchange(o.setLayout_, VK_NULL_HANDLE)),
      layout_(std::exchange(o.layout_, VK_NULL_HANDLE)),
      pipeline_(std::exchange(o.pipeline_, VK_NULL_HANDLE)) {}

Pipeline::~Pipeline() { release(); }

void Pipeline::release() {
  if (!ctx_) return;
  if (pipeline_) vkDestroyPipeline(ctx_->device(), pipeline_, nullptr);
  if (layout_) vkDestroyPipelineLayout(ctx_->device(), layout_, nullptr);
  if (setLayout_) vkDestroyDescriptorSetLayout(ctx_->device(), setLayout_, nullptr);
  pipeline_ = VK_NULL_HANDLE;
  layout_ = VK_NULL_HANDLE;
  setLayout_ = VK_NULL_HANDLE;
}

}  // namespace dm::engine
