# Few executables, shared fixtures: every *.cpp under tests/unit/ is one
# translation unit of shapesac_tests (core, models, engines, spatial, sim);
# tests/io/ builds shapesac_io_tests, which links the I/O target.
find_package(doctest REQUIRED)
find_package(rapidcheck REQUIRED)
find_package(Threads REQUIRED)

add_library(shapesac_test_support INTERFACE)
target_include_directories(shapesac_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(shapesac_test_support INTERFACE SHAPESAC_DATA_DIR="${SHAPESAC_DATA_DIR}")
target_link_libraries(shapesac_test_support INTERFACE shapesac doctest::doctest rapidcheck Threads::Threads shapesac_dev_flags)

file(GLOB SHAPESAC_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
if(SHAPESAC_SANITIZE MATCHES "thread")
  # ThreadSanitizer: only the multi-threaded tests (one sanitizer build each, not one per test).
  set(SHAPESAC_UNIT_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/threads.cpp ${CMAKE_CURRENT_SOURCE_DIR}/unit/consensus_estimators.cpp
      ${CMAKE_CURRENT_SOURCE_DIR}/unit/deadlines.cpp)
endif()
# A reduced suite, where the whole one costs too much (the arm64 cross build under
# qemu-user, scripts/test-arm64.sh): only the tests/unit/ files named here.
set(SHAPESAC_UNIT_TEST_FILES "" CACHE STRING "Build only these tests/unit/*.cpp into shapesac_tests (names; empty: all)")
if(SHAPESAC_UNIT_TEST_FILES)
  list(TRANSFORM SHAPESAC_UNIT_TEST_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/unit/ OUTPUT_VARIABLE SHAPESAC_UNIT_TESTS)
endif()
# One CTest test per doctest case, named "unit/<case>", "io/<case>" (`ctest -R "^io/"`,
# `ctest -L unit`; support/doctest_discovery.cmake lists the cases after each build). A
# case that calls SHAPESAC_SKIP (its real data file is absent, say: support/skip.hpp)
# is reported by CTest as Skipped. Property tests are seeded: the same run every time
# (override RC_PARAMS to explore).
include(${CMAKE_CURRENT_SOURCE_DIR}/support/doctest_discovery.cmake)

add_executable(shapesac_tests main.cpp ${SHAPESAC_UNIT_TESTS})
target_link_libraries(shapesac_tests PRIVATE shapesac_test_support)
shapesac_discover_doctest_cases(shapesac_tests PREFIX unit PROPERTIES ENVIRONMENT "RC_PARAMS=seed=20261213 noshrink=0")

if(SHAPESAC_HAVE_IO AND NOT SHAPESAC_SANITIZE MATCHES "thread")
  file(GLOB SHAPESAC_IO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
  if(SHAPESAC_IO_TESTS)
    add_executable(shapesac_io_tests main.cpp ${SHAPESAC_IO_TESTS})
    target_link_libraries(shapesac_io_tests PRIVATE shapesac_test_support shapesac::io ${CMAKE_DL_LIBS})
    find_package(nlohmann_json 3 CONFIG QUIET)
    if(TARGET nlohmann_json::nlohmann_json)
      target_link_libraries(shapesac_io_tests PRIVATE nlohmann_json::nlohmann_json)
    endif()
    shapesac_discover_doctest_cases(shapesac_io_tests PREFIX io PROPERTIES ENVIRONMENT "RC_PARAMS=seed=20261213")
    # PCL adapter (issue 4): Debian keeps PCL's headers in /usr/include/pcl-1.13, off the default
    # include path. Where they are found, io/test_pcl_adapter.cpp alone gets that folder (as a
    # system folder: PCL's warnings are not ours) and SHAPESAC_TEST_PCL_FOUND=1, so the adapter
    # compiles and its tests run; elsewhere the test says it skipped. Headers only (the adapter
    # uses PCL's templates): nothing to link. PCL's headers need Boost's (libpcl-dev depends on it).
    find_path(SHAPESAC_PCL_INCLUDE_DIR pcl/point_types.h
      PATH_SUFFIXES pcl-1.15 pcl-1.14 pcl-1.13 pcl-1.12 pcl-1.11
      DOC "PCL's include folder, for the PCL adapter's test only")
    find_path(SHAPESAC_BOOST_INCLUDE_DIR boost/mpl/vector.hpp DOC "Boost's include folder (PCL's headers need it)")
    set(_pcl_test ${CMAKE_CURRENT_SOURCE_DIR}/io/test_pcl_adapter.cpp)
    if(SHAPESAC_PCL_INCLUDE_DIR AND SHAPESAC_BOOST_INCLUDE_DIR AND EXISTS ${_pcl_test})
      set_property(SOURCE ${_pcl_test} APPEND PROPERTY COMPILE_OPTIONS -isystem ${SHAPESAC_PCL_INCLUDE_DIR})
      set_property(SOURCE ${_pcl_test} APPEND PROPERTY COMPILE_DEFINITIONS SHAPESAC_TEST_PCL_FOUND=1)
      message(STATUS "PCL adapter test: PCL headers in ${SHAPESAC_PCL_INCLUDE_DIR}")
    else()
      message(STATUS "PCL adapter test: PCL headers not found, it is skipped (apt-get install libpcl-dev)")
    endif()
  endif()
endif()

# A broken policy's compile error names the missing member (a host build only).
if(NOT SHAPESAC_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(contracts)
endif()

# find_package(shapesac CONFIG) from an install prefix, in a separate project
# (a host build only: the consumer's program could not run in a cross build).
if(NOT SHAPESAC_SANITIZE AND NOT CMAKE_CROSSCOMPILING)
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSHAPESAC_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DSHAPESAC_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
endif()

# libFuzzer targets for the readers and the engines (clang only):
# SHAPESAC_BUILD_FUZZERS=ON, run by scripts/sanitize.sh for a short while
# each; see docs/reliability.md. The engines' fuzzers need only the core.
if(SHAPESAC_BUILD_FUZZERS)
  file(GLOB SHAPESAC_FUZZERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  set(SHAPESAC_ENGINE_FUZZERS fuzz_consensus fuzz_hough_region fuzz_spatial)
  foreach(_fuzz IN LISTS SHAPESAC_FUZZERS)
    get_filename_component(_name ${_fuzz} NAME_WE)
    if(_name IN_LIST SHAPESAC_ENGINE_FUZZERS)
      set(_fuzz_lib shapesac)
    elseif(SHAPESAC_HAVE_IO)
      set(_fuzz_lib shapesac::io)
    else()
      continue()
    endif()
    add_executable(${_name} ${_fuzz})
    target_link_libraries(${_name} PRIVATE ${_fuzz_lib})
    target_compile_options(${_name} PRIVATE -g -O1 -fsanitize=fuzzer,address,undefined)
    target_link_options(${_name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()

# Soak test (issue 12): the tabletop pipeline over 10,000 simulated frames,
# memory must stay flat. Minutes long, so not in the default suite: configure
# with -DSHAPESAC_SOAK=ON and run `ctest -L soak`.
option(SHAPESAC_SOAK "Build the soak test (CTest label soak)" OFF)
if(SHAPESAC_SOAK)
  add_executable(shapesac_soak soak/soak_tabletop.cpp)
  target_link_libraries(shapesac_soak PRIVATE shapesac_test_support)
  add_test(NAME soak_tabletop COMMAND shapesac_soak 10000)
  set_tests_properties(soak_tabletop PROPERTIES LABELS soak TIMEOUT 5400)
endif()
