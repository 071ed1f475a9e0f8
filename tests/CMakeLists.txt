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
  set(SHAPESAC_UNIT_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/unit/threads.cpp ${CMAKE_CURRENT_SOURCE_DIR}/unit/consensus_estimators.cpp)
endif()
add_executable(shapesac_tests main.cpp ${SHAPESAC_UNIT_TESTS})
target_link_libraries(shapesac_tests PRIVATE shapesac_test_support)
# Property tests are seeded: the same run every time (override RC_PARAMS to explore).
add_test(NAME unit COMMAND shapesac_tests)
set_tests_properties(unit PROPERTIES ENVIRONMENT "RC_PARAMS=seed=20261213 noshrink=0")

if(SHAPESAC_HAVE_IO AND NOT SHAPESAC_SANITIZE MATCHES "thread")
  file(GLOB SHAPESAC_IO_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
  if(SHAPESAC_IO_TESTS)
    add_executable(shapesac_io_tests main.cpp ${SHAPESAC_IO_TESTS})
    target_link_libraries(shapesac_io_tests PRIVATE shapesac_test_support shapesac::io)
    add_test(NAME io COMMAND shapesac_io_tests)
    set_tests_properties(io PROPERTIES ENVIRONMENT "RC_PARAMS=seed=20261213")
  endif()
endif()

# find_package(shapesac CONFIG) from an install prefix, in a separate project.
if(NOT SHAPESAC_SANITIZE)
add_test(NAME consumer_find_package
  COMMAND ${CMAKE_COMMAND}
    -DSHAPESAC_SOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DSHAPESAC_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.cmake)
endif()
