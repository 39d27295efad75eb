# The orchestrator and the command-line program.
add_executable(defectmap
  cli/main.cpp
  cli/info.cpp
  cli/selftest.cpp)
target_include_directories(defectmap PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(defectmap PRIVATE defectmap_engine defectmap_ref CLI11::CLI11 spdlog::spdlog)
target_compile_definitions(defectmap PRIVATE DEFECTMAP_VERSION="${PROJECT_VERSION}")
set_target_properties(defectmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
