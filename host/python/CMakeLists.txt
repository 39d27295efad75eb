# The Python package `defectmap` (README "Python"): the pybind11 module _defectmap over defectmap_host and the
# pure-Python face in defectmap/. Built for Debian's python3 (/usr/bin/python3: the python3 first on PATH
# may be another), installed into that Python's dist-packages under the prefix.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.10 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimisation of the whole static library at every link (minutes on two cores).
pybind11_add_module(defectmap_python NO_EXTRAS module.cpp)
set_target_properties(defectmap_python PROPERTIES OUTPUT_NAME _defectmap
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/defectmap)
target_link_libraries(defectmap_python PRIVATE defectmap_host defectmap_engine defectmap_ref)
# The package in the build tree too (build/python), beside the module.
configure_file(defectmap/__init__.py ${CMAKE_BINARY_DIR}/python/defectmap/__init__.py COPYONLY)

set(DEFECTMAP_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages
  CACHE STRING "where the Python package is installed, under the prefix")
install(TARGETS defectmap_python LIBRARY DESTINATION ${DEFECTMAP_PYTHON_DIR}/defectmap)
install(FILES defectmap/__init__.py DESTINATION ${DEFECTMAP_PYTHON_DIR}/defectmap)
set(DEFECTMAP_PYTHON_DIR ${DEFECTMAP_PYTHON_DIR} PARENT_SCOPE)
set(DEFECTMAP_PYTHON ${Python_EXECUTABLE} PARENT_SCOPE)
