# A project of a defectmap user, built against the installed package only (tests/CMakeLists.txt: the
# `downstream_*` tests install the build into a prefix, configure this with CMAKE_PREFIX_PATH and run it).
cmake_minimum_required(VERSION 3.25)
project(defectmap_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(defectmap 0.1 REQUIRED)

# The whole orchestrator: runs the pipeline on a dataset.
add_executable(run_pipeline run_pipeline.cpp)
target_link_libraries(run_pipeline PRIVATE defectmap::defectmap)

# The kernels alone: a reference kernel, and the Vulkan devices the engine sees.
add_executable(kernels_only kernels_only.cpp)
target_link_libraries(kernels_only PRIVATE defectmap::engine)
target_compile_definitions(kernels_only PRIVATE SPIRV_DIR="${defectmap_SPIRV_DIR}")
