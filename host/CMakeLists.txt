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
  synth/synth.cpp
  cluster/dbscan.cpp
  cluster/instances.cpp
  scale/align.cpp
  vote/vote.cpp
  eval/detection_eval.cpp
  detect/masks.cpp
  detect/annotations.cpp
  detect/tiles.cpp
  detect/classical.cpp
  io/atomic_write.cpp
  io/colmap_model.cpp
  io/calibration.cpp
  io/poses.cpp
  io/dataset.cpp
  quantify/surface_sampler.cpp
  quantify/skeleton.cpp
  quantify/crack.cpp
  quantify/area.cpp)
target_include_directories(defectmap_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(defectmap_host PUBLIC defectmap_engine defectmap_ref Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_ximgproc nlohmann_json::nlohmann_json
  Threads::Threads OpenMP::OpenMP_CXX lz4)

add_executable(defectmap
  cli/main.cpp
  cli/info.cpp
  cli/selftest.cpp
  cli/synth_cmd.cpp)
target_link_libraries(defectmap PRIVATE defectmap_host defectmap_engine defectmap_ref CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(defectmap PRIVATE DEFECTMAP_VERSION="${PROJECT_VERSION}")
set_target_properties(defectmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
