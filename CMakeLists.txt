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
# Position-independent code everywhere: the static libraries are linked into the Python module too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# -Wno-missing-field-initializers: Vulkan structs are initialised as {VK_STRUCTURE_TYPE_...}, the rest zero.
# -Wno-restrict: GCC 12 reports std::string concatenations as overlapping memcpy (its bug 105329).
add_compile_options(-Wall -Wextra -Wpedantic -Wno-missing-field-initializers -Wno-restrict)

option(DEFECTMAP_BUILD_TESTS "Build the Catch2 test suite" ON)
option(DEFECTMAP_BUILD_BENCH "Build defectmap-bench" ON)
option(DEFECTMAP_BUILD_PYTHON "Build the Python module (pybind11; Debian pybind11-dev python3-dev)" ON)
# Sanitizers for the readers and the hostile-input tests: e.g. -DDEFECTMAP_SANITIZE=address,undefined
# (float-cast-overflow is added: an out-of-range double -> int conversion is then an error, not a wrap).
set(DEFECTMAP_SANITIZE "" CACHE STRING "sanitizers to build with (-fsanitize=...), e.g. address,undefined; empty: none")
if(DEFECTMAP_SANITIZE)
  set(DM_SAN -fsanitize=${DEFECTMAP_SANITIZE} -fno-omit-frame-pointer)
  if(DEFECTMAP_SANITIZE MATCHES "undefined")
    list(APPEND DM_SAN -fsanitize=float-cast-overflow -fno-sanitize-recover=undefined,float-cast-overflow)
  endif()
  add_compile_options(${DM_SAN})
  add_link_options(${DM_SAN})
  message(STATUS "defectmap: sanitizers ${DM_SAN}")
endif()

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
if(DEFECTMAP_BUILD_PYTHON)
  add_subdirectory(host/python)
endif()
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

# Install: the programs, the libraries with their headers, the SPIR-V, and a CMake package
# (find_package(defectmap): defectmap::defectmap, defectmap::engine, defectmap::ref).
include(CMakePackageConfigHelpers)
install(TARGETS defectmap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(DEFECTMAP_BUILD_BENCH)
  install(TARGETS defectmap-bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(TARGETS defectmap_host defectmap_engine defectmap_ref defectmap_iface EXPORT defectmapTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/defectmap)
set(DEFECTMAP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/defectmap)
install(EXPORT defectmapTargets NAMESPACE defectmap:: DESTINATION ${DEFECTMAP_CMAKE_DIR})
configure_package_config_file(host/install/defectmapConfig.cmake.in ${CMAKE_BINARY_DIR}/defectmapConfig.cmake
  INSTALL_DESTINATION ${DEFECTMAP_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/defectmapConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/defectmapConfig.cmake ${CMAKE_BINARY_DIR}/defectmapConfigVersion.cmake
  DESTINATION ${DEFECTMAP_CMAKE_DIR})
