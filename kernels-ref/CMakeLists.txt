# Plain C++ twins of every kernel. No Vulkan here: the pipeline runs on these alone with --device ref.
add_library(defectmap_ref STATIC
  area_integrate.cpp
  depth_warp.cpp
  scale_map.cpp
  project_vote.cpp)
target_include_directories(defectmap_ref PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/defectmap>)
set_target_properties(defectmap_ref PROPERTIES EXPORT_NAME ref)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/defectmap/kernels-ref FILES_MATCHING PATTERN "*.h")
target_link_libraries(defectmap_ref PUBLIC defectmap_iface PRIVATE Eigen3::Eigen)
# Exactly the arithmetic written: no fused multiply-add, no reassociation.
target_compile_options(defectmap_ref PRIVATE -ffp-contract=off -fno-fast-math)
