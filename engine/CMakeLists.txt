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
  kernels_fingerprint.cpp
  kernels/area_integrate.cpp
  kernels/copy.cpp
  kernels/depth_warp.cpp
  kernels/scale_map.cpp
  kernels/project_vote.cpp)
target_include_directories(defectmap_engine PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/defectmap>)
# The generated SPIR-V headers by path (not by linking the build-tree-only target, so the export is clean).
target_include_directories(defectmap_engine PRIVATE ${DEFECTMAP_SPIRV_DIR})
add_dependencies(defectmap_engine defectmap_spirv)
target_link_libraries(defectmap_engine
  PUBLIC Vulkan::Vulkan defectmap_iface defectmap_ref
  PRIVATE spdlog::spdlog)
# Installed as defectmap::engine: the kernels alone (Vulkan wrappers and their reference twins).
set_target_properties(defectmap_engine PROPERTIES EXPORT_NAME engine)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/defectmap/engine FILES_MATCHING PATTERN "*.h")
