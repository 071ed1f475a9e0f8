# shapesac_tabletop_objects: paper 003's cups and boxes on a table in a depth
# image or an organized cloud, and --evaluate DIR to reproduce its Table I on a
# simulator dataset. Needs shapesac::io (PCD, PNG), nlohmann-json and CLI11.
if(NOT TARGET shapesac::io)
  message(STATUS "shapesac_tabletop_objects skipped: needs shapesac::io")
  return()
endif()
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
add_executable(shapesac_tabletop_objects main.cpp)
target_link_libraries(shapesac_tabletop_objects PRIVATE shapesac::shapesac shapesac::io shapesac_dev_flags CLI11::CLI11
                      nlohmann_json::nlohmann_json)
