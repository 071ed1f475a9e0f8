# shapesac_ground_normal: paper 002's ground-plane normal on a rolling
# spherical robot, over a simulator LiDAR dataset (shapesac_simulate --kind
# lidar) or a folder of PCD / KITTI .bin frames; --evaluate prints Tables II
# and III and plots the Fig. 6-like error over time (gnuplot, optional at run
# time). Needs shapesac::io (PCD), nlohmann-json (ground truth) and CLI11.
if(NOT TARGET shapesac::io)
  message(STATUS "shapesac_ground_normal skipped: needs shapesac::io")
  return()
endif()
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3 CONFIG QUIET)
add_executable(shapesac_ground_normal main.cpp)
target_link_libraries(shapesac_ground_normal PRIVATE shapesac::shapesac shapesac::io shapesac_dev_flags)
if(TARGET CLI11::CLI11)
  target_link_libraries(shapesac_ground_normal PRIVATE CLI11::CLI11)
endif()
if(TARGET nlohmann_json::nlohmann_json)
  target_link_libraries(shapesac_ground_normal PRIVATE nlohmann_json::nlohmann_json)
endif()
