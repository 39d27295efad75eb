# The Vulkan runtime: context and device choice, buffers, pipelines and their cache, command recording
# and timing, and one typed wrapper per kernel (kernels/).
add_library(defectmap_engine STATIC
  error.cpp
  device_choice.cpp
  context.cpp
  buffer.cpp
  pipeline.cpp
  recorder.cpp
  grid.cpp
  kernels/area_integrate.cpp
  kernels/copy.cpp
  kernels/depth_warp.cpp
  kernels/scale_map.cpp
  kernels/project_vote.cpp)
target_include_directories(defectmap_engine PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(defectmap_engine
  PUBLIC Vulkan::Vulkan defectmap_iface defectmap_ref
  PRIVATE defectmap_spirv_headers spdlog::spdlog)
