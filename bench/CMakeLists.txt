# defectmap-bench: a separate program, never assertions in tests.
# OpenCV rgbd: cv::rgbd::registerDepth, the peer of depth_warp.
find_package(OpenCV 4 REQUIRED COMPONENTS rgbd)
add_executable(defectmap-bench
  main.cpp
  harness.cpp
  cases/copy_bench.cpp
  cases/area_integrate_bench.cpp
  cases/cluster_bench.cpp
  cases/scale_bench.cpp
  cases/vote_bench.cpp
  cases/pipeline_bench.cpp)
target_include_directories(defectmap-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
target_link_libraries(defectmap-bench PRIVATE defectmap_host defectmap_engine defectmap_ref defectmap_testdata
  opencv_core opencv_imgproc opencv_rgbd CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog)
set_target_properties(defectmap-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# Open3D's DBSCAN as the clustering peer, when installed (setup.sh installs libopen3d-dev).
find_package(Open3D CONFIG QUIET)
if(Open3D_FOUND)
  target_compile_definitions(defectmap-bench PRIVATE DEFECTMAP_HAVE_OPEN3D)
  target_link_libraries(defectmap-bench PRIVATE Open3D::Open3D)
  message(STATUS "defectmap-bench: Open3D ${Open3D_VERSION} as the clustering peer")
else()
  message(STATUS "defectmap-bench: Open3D not found; the clustering benchmark runs without a peer")
endif()
