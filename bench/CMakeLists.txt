# defectmap-bench: a separate program, never assertions in tests.
add_executable(defectmap-bench
  main.cpp
  harness.cpp
  cases/copy_bench.cpp
  cases/area_integrate_bench.cpp)
target_include_directories(defectmap-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR})
target_link_libraries(defectmap-bench PRIVATE defectmap_engine defectmap_ref defectmap_testdata
  opencv_core opencv_imgproc CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog)
set_target_properties(defectmap-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
