# The orchestrator (a library the tests link) and the command-line program.
add_library(defectmap_host STATIC
  geom/camera.cpp
  geom/pose.cpp
  synth/scene.cpp
  synth/defects.cpp
  synth/texture.cpp
  synth/trajectory.cpp
  synth/sensor.cpp
  synth/render.cpp
  synth/detector.cpp
  synth/photometry.cpp
  synth/synth.cpp
  cluster/dbscan.cpp
  cluster/instances.cpp
  cluster/min_size.cpp
  cluster/plane_raster.cpp
  cluster/area_fragments.cpp
  core/backend.cpp
  core/version.cpp
  core/transfer.cpp
  scale/align.cpp
  vote/cull.cpp
  vote/vote.cpp
  vote/few_views.cpp
  vote/region_classes.cpp
  eval/detection_eval.cpp
  eval/ground_truth.cpp
  eval/miss_views.cpp
  eval/width_split.cpp
  detect/masks.cpp
  detect/annotations.cpp
  detect/tiles.cpp
  detect/classical.cpp
  io/atomic_write.cpp
  io/colmap_model.cpp
  io/colmap_text.cpp
  io/colmap_binary.cpp
  io/calibration.cpp
  io/poses.cpp
  io/dataset.cpp
  io/image_file.cpp
  quantify/surface_sampler.cpp
  quantify/skeleton.cpp
  quantify/crack_profile.cpp
  quantify/bar_fit.cpp
  quantify/crack.cpp
  quantify/crack_width.cpp
  quantify/crack_points.cpp
  quantify/crack_strokes.cpp
  quantify/crack_trace.cpp
  quantify/crack_network.cpp
  quantify/area.cpp
  quantify/mask_components.cpp
  quantify/mask_margin.cpp
  quantify/region_refine.cpp
  quantify/grades.cpp
  quantify/views.cpp
  quantify/area_pieces.cpp
  quantify/defect_record.cpp
  sfm/densify.cpp
  sfm/metric_scale.cpp
  sfm/colmap_runner.cpp
  sfm/colmap_diagnosis.cpp
  detect/frame_masks.cpp
  run/config.cpp
  report/defects_json.cpp
  report/ply.cpp
  report/las.cpp
  report/inspection_map.cpp
  report/surface_names.cpp
  report/ifc.cpp
  report/ifc_geometry.cpp
  report/html_report.cpp
  run/progress.cpp
  run/stage_cache.cpp
  run/frame_product.cpp
  run/dataset_stage.cpp
  run/frames_stage.cpp
  run/reconstruct_stage.cpp
  run/densify_stage.cpp
  run/vote_stage.cpp
  run/cluster_stage.cpp
  run/measure_view.cpp
  run/defect_records.cpp
  run/quantify_stage.cpp
  run/area_traces.cpp
  run/crack_traces.cpp
  run/outputs_stage.cpp
  run/run_json.cpp
  run/run_status.cpp
  run/run_log.cpp
  run/device_probe.cpp
  run/interrupt.cpp
  run/pipeline.cpp)
target_include_directories(defectmap_host PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/..>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/defectmap>)
# Installed as defectmap::defectmap: the whole orchestrator (datasets, the pipeline, quantification, reports).
set_target_properties(defectmap_host PROPERTIES EXPORT_NAME defectmap)
install(DIRECTORY ./ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/defectmap FILES_MATCHING PATTERN "*.h" PATTERN "cli" EXCLUDE
        PATTERN "node_modules" EXCLUDE)
# three.js for the report's 3D view, from npm (setup.sh; pinned by report/viewer/package-lock.json), assembled into
# the library with .incbin; without it the report has no 3D view and says so.
set(DM_THREE_JS ${CMAKE_CURRENT_SOURCE_DIR}/report/viewer/node_modules/three/build/three.min.js)
if(EXISTS ${DM_THREE_JS})
  configure_file(report/three_js_embed.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/three_js_embed.cpp @ONLY)
  set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/generated/three_js_embed.cpp PROPERTIES OBJECT_DEPENDS ${DM_THREE_JS})
  target_sources(defectmap_host PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated/three_js_embed.cpp)
  message(STATUS "report: three.js found, the report has a 3D view")
else()
  target_sources(defectmap_host PRIVATE report/three_js_absent.cpp)
  message(STATUS "report: three.js not found (run setup.sh): the report will have no 3D view")
endif()
target_link_libraries(defectmap_host PUBLIC defectmap_engine defectmap_ref Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_ximgproc nlohmann_json::nlohmann_json yaml-cpp
  spdlog::spdlog Threads::Threads OpenMP::OpenMP_CXX lz4 xxhash)

add_executable(defectmap
  cli/main.cpp
  cli/info.cpp
  cli/selftest.cpp
  cli/synth_cmd.cpp
  cli/run_cmd.cpp
  cli/eval_cmd.cpp
  cli/tiles_cmd.cpp)
target_link_libraries(defectmap PRIVATE defectmap_host defectmap_engine defectmap_ref CLI11::CLI11 spdlog::spdlog)
set_target_properties(defectmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The version (core/version.cpp): the project's, and `git describe` of the checkout, refreshed at every build.
set_source_files_properties(core/version.cpp PROPERTIES COMPILE_DEFINITIONS DEFECTMAP_VERSION="${PROJECT_VERSION}")
add_custom_target(defectmap_git_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/git_version.h
          -P ${PROJECT_SOURCE_DIR}/host/install/git_version.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/git_version.h
  COMMENT "git describe" VERBATIM)
add_dependencies(defectmap_host defectmap_git_version)

# The built-in grade tables, embedded so the program needs no data files beside it.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/quantify/grades.json DEFECTMAP_GRADES_JSON)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/grades_data.h.in
  "// Generated from host/quantify/grades.json.\n#pragma once\ninline constexpr const char* kGradesJson = R\"dmgrades(@DEFECTMAP_GRADES_JSON@)dmgrades\";\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/grades_data.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/grades_data.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/quantify/grades.json)
target_include_directories(defectmap_host PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report/defects.schema.json DEFECTMAP_DEFECTS_SCHEMA)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/generated/defects_schema.h.in
  "// Generated from host/report/defects.schema.json.\n#pragma once\ninline constexpr const char* kDefectsSchema = R\"dmschema(@DEFECTMAP_DEFECTS_SCHEMA@)dmschema\";\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/generated/defects_schema.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/defects_schema.h @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/report/defects.schema.json)
