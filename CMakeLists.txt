cmake_minimum_required(VERSION 3.25)
project(defectmap VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the kernels and the reference are benchmarked, and the tests run big images.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# -Wno-missing-field-initializers: Vulkan structs are initialised as {VK_STRUCTURE_TYPE_...}, the rest zero.
# -Wno-restrict: GCC 12 reports std::string concatenations as overlapping memcpy (its bug 105329).
add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers -Wno-restrict)

option(DEFECTMAP_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DEFECTMAP_BUILD_BENCH "Build defectmap-bench" ON)

find_package(Vulkan REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs ximgproc)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)  # FLANN's multi-core radius search
find_path(FLANN_INCLUDE_DIR flann/flann.hpp REQUIRED)

add_subdirectory(shaders)
add_subdirectory(kernels-ref)
add_subdirectory(engine)
add_subdirectory(host)
if(DEFECTMAP_BUILD_TESTS OR DEFECTMAP_BUILD_BENCH)
  add_subdirectory(tests/support)
endif()
if(DEFECTMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DEFECTMAP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
