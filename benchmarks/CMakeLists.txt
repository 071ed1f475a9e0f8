# Google Benchmark, Release. Every benchmarks/bench_*.cpp goes into
# shapesac_bench; benchmarks/io/*.cpp into shapesac_io_bench (links the I/O
# target); benchmarks/peers/ is built only when the peers (PCL, Open3D) exist.
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
file(GLOB SHAPESAC_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(shapesac_bench ${SHAPESAC_BENCHES})
target_include_directories(shapesac_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(shapesac_bench PRIVATE SHAPESAC_DATA_DIR="${SHAPESAC_DATA_DIR}")
target_link_libraries(shapesac_bench PRIVATE shapesac shapesac_dev_flags benchmark::benchmark_main Threads::Threads)

if(SHAPESAC_HAVE_IO)
  file(GLOB SHAPESAC_IO_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)
  if(SHAPESAC_IO_BENCHES)
    add_executable(shapesac_io_bench ${SHAPESAC_IO_BENCHES})
    target_include_directories(shapesac_io_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(shapesac_io_bench PRIVATE SHAPESAC_DATA_DIR="${SHAPESAC_DATA_DIR}")
    target_link_libraries(shapesac_io_bench PRIVATE shapesac::io shapesac_dev_flags benchmark::benchmark_main)
  endif()
endif()

# Highway's version of the plane count kernel, for the portable-SIMD comparison
# (docs/performance.md); built only where libhwy-dev is installed.
find_package(hwy CONFIG QUIET)
if(hwy_FOUND)
  add_executable(shapesac_highway_bench highway/bench_highway.cpp)
  target_include_directories(shapesac_highway_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(shapesac_highway_bench PRIVATE shapesac_dev_flags hwy::hwy benchmark::benchmark_main)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/peers/CMakeLists.txt)
  add_subdirectory(peers)
endif()
