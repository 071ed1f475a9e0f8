# shapesac_scene_shapes_eval: the whole-scene detector on simulated rooms and
# tabletops, scored against the primitives (precision and recall by shape
# type). Needs CLI11 (header-only Debian package).
find_package(CLI11 CONFIG QUIET)
if(NOT TARGET CLI11::CLI11)
  message(STATUS "shapesac_scene_shapes_eval skipped: needs CLI11")
  return()
endif()
add_executable(shapesac_scene_shapes_eval main.cpp)
target_link_libraries(shapesac_scene_shapes_eval PRIVATE shapesac::shapesac CLI11::CLI11 shapesac_dev_flags)
