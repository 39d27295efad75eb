# Seeded input generators shared by the tests and the benchmark (no Catch2 here).
add_library(defectmap_testdata STATIC random_image.cpp)
target_include_directories(defectmap_testdata PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
