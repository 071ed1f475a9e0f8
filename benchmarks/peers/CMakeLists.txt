# Peer benchmarks: PCL and Open3D side by side with shapesac on the same
# clouds (docs/performance.md; run everything with scripts/bench-peers.sh).
# Off by default (CI builds without the peers): configure with
#   -DSHAPESAC_BUILD_PEER_BENCHMARKS=ON
# after `apt-get install libpcl-dev libopen3d-dev`. Each missing peer is
# skipped with a message; nothing is built when neither is found.
option(SHAPESAC_BUILD_PEER_BENCHMARKS "Build the PCL / Open3D peer benchmarks (benchmarks/peers)" OFF)
if(NOT SHAPESAC_BUILD_PEER_BENCHMARKS)
  return()
endif()
if(NOT SHAPESAC_HAVE_IO)
  message(STATUS "peer benchmarks skipped: they read the real frames through shapesac::io (needs libpng-dev, liblzf-dev)")
  return()
endif()

set(_peer_sources ${CMAKE_CURRENT_SOURCE_DIR}/plane_ours.cpp ${CMAKE_CURRENT_SOURCE_DIR}/spatial_ours.cpp)
set(_peer_libs)

# Debian's PCL config loads VTK, whose targets name MPI::MPI_C (we use no VTK
# or MPI code): find MPI's C target first, or stand in an empty one.
include(CheckLanguage)
check_language(C)
if(CMAKE_C_COMPILER)
  enable_language(C)
  find_package(MPI QUIET COMPONENTS C)
endif()
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(PCL 1.10 QUIET COMPONENTS common search kdtree sample_consensus segmentation features filters)
if(PCL_FOUND)
  message(STATUS "peer benchmarks: PCL ${PCL_VERSION} found")
  list(APPEND _peer_sources ${CMAKE_CURRENT_SOURCE_DIR}/plane_pcl.cpp ${CMAKE_CURRENT_SOURCE_DIR}/cylinder_pcl.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/spatial_pcl.cpp)
  list(APPEND _peer_libs ${PCL_LIBRARIES})
else()
  message(STATUS "peer benchmarks: PCL not found, its rows are skipped (apt-get install libpcl-dev)")
endif()

find_package(Open3D QUIET)
if(Open3D_FOUND)
  message(STATUS "peer benchmarks: Open3D ${Open3D_VERSION} found")
  list(APPEND _peer_sources ${CMAKE_CURRENT_SOURCE_DIR}/plane_open3d.cpp)
  list(APPEND _peer_libs Open3D::Open3D)
else()
  message(STATUS "peer benchmarks: Open3D not found, its rows are skipped (apt-get install libopen3d-dev)")
endif()

# CGAL's Efficient RANSAC beside our scene detector (shapes_peer.cpp): its own
# program, built only when CGAL (Debian libcgal-dev, header-only) is found.
find_package(CGAL QUIET)
if(CGAL_FOUND)
  message(STATUS "peer benchmarks: CGAL ${CGAL_VERSION} found (shapesac_shapes_peer_bench)")
  add_executable(shapesac_shapes_peer_bench ${CMAKE_CURRENT_SOURCE_DIR}/shapes_peer.cpp)
  target_compile_definitions(shapesac_shapes_peer_bench PRIVATE SHAPESAC_PEER_CGAL=1 SHAPESAC_DATA_DIR="${SHAPESAC_DATA_DIR}")
  target_link_libraries(shapesac_shapes_peer_bench PRIVATE shapesac::io shapesac_dev_flags benchmark::benchmark_main Threads::Threads CGAL::CGAL)
else()
  message(STATUS "peer benchmarks: CGAL not found, the scene-shapes rows are skipped (apt-get install libcgal-dev)")
endif()

if(NOT PCL_FOUND AND NOT Open3D_FOUND)
  message(STATUS "peer benchmarks skipped: neither PCL nor Open3D found")
  return()
endif()

add_executable(shapesac_peer_bench ${_peer_sources})
target_include_directories(shapesac_peer_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
if(PCL_FOUND)
  # The peers' own headers are system headers: their warnings are not ours.
  target_include_directories(shapesac_peer_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(shapesac_peer_bench PRIVATE ${PCL_DEFINITIONS} SHAPESAC_PEER_PCL=1)
endif()
target_compile_definitions(shapesac_peer_bench PRIVATE SHAPESAC_DATA_DIR="${SHAPESAC_DATA_DIR}")
target_link_libraries(shapesac_peer_bench PRIVATE shapesac::io shapesac_dev_flags benchmark::benchmark_main Threads::Threads ${_peer_libs})

# The small plane in a large cloud (bench_robust.cpp's clutter scenes) for
# PCL's and Open3D's plane RANSAC beside ours: its own program, so that it
# builds without the frames' peers (clutter_peer.cpp).
add_executable(shapesac_clutter_peer_bench ${CMAKE_CURRENT_SOURCE_DIR}/clutter_peer.cpp)
target_include_directories(shapesac_clutter_peer_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
if(PCL_FOUND)
  target_include_directories(shapesac_clutter_peer_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_compile_definitions(shapesac_clutter_peer_bench PRIVATE ${PCL_DEFINITIONS} SHAPESAC_PEER_PCL=1)
endif()
if(Open3D_FOUND)
  target_compile_definitions(shapesac_clutter_peer_bench PRIVATE SHAPESAC_PEER_OPEN3D=1)
endif()
target_link_libraries(shapesac_clutter_peer_bench PRIVATE shapesac::shapesac shapesac_dev_flags benchmark::benchmark_main Threads::Threads
                      ${_peer_libs})
