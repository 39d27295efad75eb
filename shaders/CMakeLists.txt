# GLSL compute kernels -> SPIR-V (glslangValidator, validated with --spirv-val) -> C headers in the build
# tree, embedded in the engine library. Includes are tracked through glslang's depfile, so editing an
# interface header in iface/ rebuilds every shader that includes it. Nothing generated is committed.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

set(DEFECTMAP_KERNELS area_integrate copy depth_warp_project depth_warp_raster depth_warp_raster64 depth_warp_resolve scale_map project_vote)
set(SPIRV_DIR ${CMAKE_CURRENT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${SPIRV_DIR})

# One glslang run: `src` to `out`, with `extra` options; its includes tracked by the depfile.
function(defectmap_glslang src out comment)
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.1 -Os -I${CMAKE_CURRENT_SOURCE_DIR} ${ARGN}
            --depfile ${out}.d -o ${out} ${src}
    DEPENDS ${src}
    DEPFILE ${out}.d
    COMMENT "glslang ${comment}"
    VERBATIM)
endfunction()

set(headers "")
set(binaries "")
foreach(kernel IN LISTS DEFECTMAP_KERNELS)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/${kernel}.comp)
  # Validated SPIR-V as a C array, embedded in the engine.
  defectmap_glslang(${src} ${SPIRV_DIR}/${kernel}.spv.h "${kernel}.comp" --spirv-val --vn ${kernel}_spirv)
  list(APPEND headers ${SPIRV_DIR}/${kernel}.spv.h)
  # The same SPIR-V as a plain .spv file, installed (share/defectmap/spirv) for tools that load it themselves.
  defectmap_glslang(${src} ${SPIRV_DIR}/${kernel}.spv "${kernel}.comp (.spv)")
  list(APPEND binaries ${SPIRV_DIR}/${kernel}.spv)
endforeach()
add_custom_target(defectmap_spirv DEPENDS ${headers} ${binaries})
install(FILES ${binaries} DESTINATION ${CMAKE_INSTALL_DATADIR}/defectmap/spirv)

# The interface headers (iface/*.h) are shared by GLSL and C++: this target carries their include path.
add_library(defectmap_iface INTERFACE)
target_include_directories(defectmap_iface INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/defectmap>)
set_target_properties(defectmap_iface PROPERTIES EXPORT_NAME iface)
install(DIRECTORY iface DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/defectmap FILES_MATCHING PATTERN "*.h")

# The embedded SPIR-V (engine/pipeline.cpp and the tests include the generated headers); build tree only.
add_library(defectmap_spirv_headers INTERFACE)
target_include_directories(defectmap_spirv_headers INTERFACE ${SPIRV_DIR})
add_dependencies(defectmap_spirv_headers defectmap_spirv)
set(DEFECTMAP_SPIRV_DIR ${SPIRV_DIR} PARENT_SCOPE)
