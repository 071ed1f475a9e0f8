# shapesac_pso_region_growing: paper 001's plane detector (PSO-seeded region
# growing over the simplified plane detector) on simulated SR-3000 frames or on
# organized PCD / 16-bit depth PNG files. Needs shapesac::io (PNG, PCD) and CLI11.
if(NOT TARGET shapesac::io)
  message(STATUS "shapesac_pso_region_growing skipped: needs shapesac::io")
  return()
endif()
find_package(CLI11 CONFIG QUIET)
add_executable(shapesac_pso_region_growing main.cpp)
target_link_libraries(shapesac_pso_region_growing PRIVATE shapesac::shapesac shapesac::io shapesac_dev_flags)
if(TARGET CLI11::CLI11)
  target_link_libraries(shapesac_pso_region_growing PRIVATE CLI11::CLI11)
endif()
