cmake_minimum_required(VERSION 3.18)
project(yade_geogrid LANGUAGES CXX)

# yade-geogrid: a YADE plugin (C++) and Python package for DEM of geogrid-reinforced
# granular layers. The kernels (pure maths) build and test without YADE; the plugin needs
# a configured and installed YADE, normally set up by scripts/bootstrap.
set(YADE_BUILD_DIR "" CACHE PATH "A configured YADE build directory (its flags are reused)")
set(YADE_PREFIX "" CACHE PATH "The install prefix of that YADE")
set(YADE_SOURCE_DIR "" CACHE PATH "The YADE source tree (for YADE's own examples in benchmarks)")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(Python3 REQUIRED COMPONENTS Interpreter)
enable_testing()

# ---------------------------------------------------------------- kernels and their unit tests
add_library(geogrid_kernels INTERFACE)
target_include_directories(geogrid_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/pkg/geogrid/kernels)
target_link_libraries(geogrid_kernels INTERFACE Eigen3::Eigen)
target_compile_features(geogrid_kernels INTERFACE cxx_std_17)

file(GLOB KERNEL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/*.cpp)
add_executable(kernel_tests ${KERNEL_TEST_SOURCES})
target_compile_options(kernel_tests PRIVATE -Wall -Wextra)
target_link_libraries(kernel_tests PRIVATE geogrid_kernels GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(kernel_tests TEST_PREFIX "kernel." DISCOVERY_TIMEOUT 60)

# ---------------------------------------------------------------- the YADE plugin
if(YADE_BUILD_DIR)
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/YadeBuildFlags.cmake)
  file(GLOB PLUGIN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pkg/geogrid/*.cpp)
  add_library(yade_geogrid SHARED ${PLUGIN_SOURCES})
  target_include_directories(yade_geogrid PRIVATE ${YADE_CXX_INCLUDES} ${CMAKE_CURRENT_SOURCE_DIR}/pkg/geogrid)
  target_compile_definitions(yade_geogrid PRIVATE ${YADE_CXX_DEFINES})
  target_compile_options(yade_geogrid PRIVATE ${YADE_CXX_FLAGS})
  # YADE's own libraries first (so that loading this plugin loads what it derives from), then boost.
  set(YADE_OWN_LIBS "")
  foreach(_lib yade pkg_common pkg_dem)
    if(NOT EXISTS "${YADE_LIB_DIR}/lib${_lib}.so")
      message(FATAL_ERROR "${YADE_LIB_DIR}/lib${_lib}.so not found: is YADE installed in ${YADE_PREFIX}?")
    endif()
    list(APPEND YADE_OWN_LIBS "${YADE_LIB_DIR}/lib${_lib}.so")
  endforeach()
  target_link_libraries(yade_geogrid PRIVATE ${YADE_OWN_LIBS} ${YADE_LINK_LIBS})
  set_target_properties(yade_geogrid PROPERTIES OUTPUT_NAME yade_geogrid
                        INSTALL_RPATH "${YADE_LIB_DIR}" BUILD_WITH_INSTALL_RPATH ON)
  # YADE loads every lib*.so under its library directory at start-up.
  install(TARGETS yade_geogrid LIBRARY DESTINATION "${YADE_LIB_DIR}/geogrid")
  # The package is copied afresh, so that no module moved or deleted in the checkout lingers
  # in YADE's library directory (which YADE puts first on sys.path).
  install(CODE "file(REMOVE_RECURSE \"${YADE_LIB_DIR}/py/yade_geogrid\")")
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/py/yade_geogrid DESTINATION "${YADE_LIB_DIR}/py"
          PATTERN "__pycache__" EXCLUDE)

  # Integration tests: pytest on YADE's Python, against the installed plugin.
  set(GEOGRID_TEST_ENV "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}/py:${YADE_LIB_DIR}/py" "OMP_NUM_THREADS=1" "GEOGRID_YADE=${YADE_EXECUTABLE}"
      "GEOGRID_YADE_SOURCE=${YADE_SOURCE_DIR}")
  # Two entries, so that `ctest -j2` runs them side by side (each test process on 1 thread):
  # the sample-building files, and every other file.
  set(_py_dir ${CMAKE_CURRENT_SOURCE_DIR}/tests/py)
  set(_py_samples ${_py_dir}/test_campaign.py ${_py_dir}/test_subballast.py ${_py_dir}/test_subballast_shapes.py)
  file(GLOB _py_all CONFIGURE_DEPENDS ${_py_dir}/test_*.py)
  set(_py_rest ${_py_all})
  list(REMOVE_ITEM _py_rest ${_py_samples})
  add_test(NAME python_samples COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${_py_samples})
  add_test(NAME python COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${_py_rest})
  set_tests_properties(python python_samples PROPERTIES ENVIRONMENT "${GEOGRID_TEST_ENV}" TIMEOUT 1800)
  # The package's numpy layer (sheets, records, the report, the quasi-static check) with no
  # YADE on the path at all, as a user's plain python3 runs it.
  set(_py_plain ${_py_dir}/test_sheets.py ${_py_dir}/test_records.py ${_py_dir}/test_report.py ${_py_dir}/test_run_folder.py
      ${_py_dir}/test_quasi_static_check.py ${_py_dir}/test_machine.py ${_py_dir}/test_findings.py)
  add_test(NAME python_without_yade COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${_py_plain})
  set_tests_properties(python_without_yade PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_SOURCE_DIR}/py;GEOGRID_WITHOUT_YADE=1" TIMEOUT 600)
  # YADE's own suite must still pass with the plugin loaded.
  add_test(NAME yade_selftest COMMAND ${YADE_EXECUTABLE} --test)
  set_tests_properties(yade_selftest PROPERTIES TIMEOUT 1800)
endif()
