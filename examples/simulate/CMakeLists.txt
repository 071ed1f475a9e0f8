# shapesac_simulate: writes a simulated dataset (tabletop Kinect / SR-3000
# scenes or paper 002 LiDAR sequences) with ground truth. Needs shapesac::io
# (PCD + PNG), nlohmann-json and CLI11 (both header-only Debian packages).
if(NOT TARGET shapesac::io)
  message(STATUS "shapesac_simulate skipped: needs shapesac::io")
  return()
endif()
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3 CONFIG QUIET)
add_executable(shapesac_simulate main.cpp)
target_link_libraries(shapesac_simulate PRIVATE shapesac::shapesac shapesac::io shapesac_dev_flags)
if(TARGET CLI11::CLI11)
  target_link_libraries(shapesac_simulate PRIVATE CLI11::CLI11)
endif()
if(TARGET nlohmann_json::nlohmann_json)
  target_link_libraries(shapesac_simulate PRIVATE nlohmann_json::nlohmann_json)
endif()
