cmake_minimum_required(VERSION 3.16)
project(shapesac VERSION 0.1.0 DESCRIPTION "Robust geometric estimators for robotics point clouds" LANGUAGES CXX)

# Top-level only: a parent project that add_subdirectory()s us gets the library
# target and nothing else unless it asks.
set(_shapesac_top OFF)
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(_shapesac_top ON)
endif()

option(SHAPESAC_BUILD_TESTS "Build the test suite" ${_shapesac_top})
option(SHAPESAC_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ${_shapesac_top})
option(SHAPESAC_BUILD_EXAMPLES "Build the example pipelines and the shapesac tool" ${_shapesac_top})
option(SHAPESAC_BUILD_IO "Build the I/O target (liblzf, libpng)" ON)
option(SHAPESAC_WARNINGS_AS_ERRORS "Treat warnings as errors in our own targets" OFF)
option(SHAPESAC_BUILD_FUZZERS "Build the libFuzzer targets (clang)" OFF)
option(SHAPESAC_NATIVE "Compile tests/benchmarks/examples with -march=native" OFF)
set(SHAPESAC_SANITIZE "" CACHE STRING
    "Sanitizers for our own binaries (tests, benchmarks, examples): address,undefined or thread")
set(SHAPESAC_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data/real" CACHE PATH
    "Real sensor frames (../shared/data/real); tests that need them skip when absent")
# The Python module (python/): built where pybind11 and NumPy are found (it
# says so and is skipped otherwise). Off under sanitizers: an instrumented
# module cannot be loaded by an uninstrumented python3.
if(SHAPESAC_SANITIZE)
  set(_shapesac_python_default OFF)
else()
  set(_shapesac_python_default ${_shapesac_top})
endif()
option(SHAPESAC_BUILD_PYTHON "Build the shapesac Python module (pybind11-dev, python3-numpy)" ${_shapesac_python_default})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND _shapesac_top)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann REQUIRED)

# --- shapesac::shapesac — header-only core, Eigen and nanoflann only -------
add_library(shapesac INTERFACE)
add_library(shapesac::shapesac ALIAS shapesac)
target_compile_features(shapesac INTERFACE cxx_std_17)
target_include_directories(shapesac INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(shapesac INTERFACE Eigen3::Eigen nanoflann::nanoflann)

# Flags for our own binaries (never forced onto users of the interface target).
add_library(shapesac_dev_flags INTERFACE)
target_compile_options(shapesac_dev_flags INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${SHAPESAC_WARNINGS_AS_ERRORS}>:-Werror>
  $<$<BOOL:${SHAPESAC_NATIVE}>:-march=native>)

if(SHAPESAC_SANITIZE)
  target_compile_options(shapesac_dev_flags INTERFACE -fsanitize=${SHAPESAC_SANITIZE} -fno-omit-frame-pointer
    -fno-sanitize-recover=all -g)
  target_link_options(shapesac_dev_flags INTERFACE -fsanitize=${SHAPESAC_SANITIZE})
endif()

include(cmake/io.cmake)

# --- install + package config -----------------------------------------------
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS shapesac EXPORT shapesacTargets)
install(EXPORT shapesacTargets NAMESPACE shapesac:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shapesac)
configure_package_config_file(cmake/shapesacConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/shapesacConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shapesac)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/shapesacConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shapesacConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/shapesacConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shapesac)

if(SHAPESAC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SHAPESAC_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(SHAPESAC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SHAPESAC_BUILD_PYTHON AND TARGET shapesac::io)
  add_subdirectory(python)
endif()

# API reference: `cmake --build build --target docs` (needs Debian doxygen).
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_NAME shapesac)
  set(DOXYGEN_PROJECT_NUMBER ${PROJECT_VERSION})
  set(DOXYGEN_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/docs)
  set(DOXYGEN_EXTRACT_ALL YES)
  set(DOXYGEN_RECURSIVE YES)
  set(DOXYGEN_USE_MDFILE_AS_MAINPAGE ${CMAKE_CURRENT_SOURCE_DIR}/docs/index.md)
  set(DOXYGEN_EXCLUDE_SYMBOLS "detail")
  set(DOXYGEN_WARN_LOGFILE ${CMAKE_CURRENT_BINARY_DIR}/doxygen-warnings.log)
  doxygen_add_docs(docs ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR}/docs
    COMMENT "API reference into ${CMAKE_CURRENT_BINARY_DIR}/docs/html")
endif()
