# shapesac_table_plane: paper 000's table plane of a depth image or an
# organized cloud, and --evaluate DIR to reproduce its Table 1 on a simulator
# dataset. Needs shapesac::io (PCD, PNG), nlohmann-json and CLI11.
if(NOT TARGET shapesac::io)
  message(STATUS "shapesac_table_plane skipped: needs shapesac::io")
  return()
endif()
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
add_executable(shapesac_table_plane main.cpp)
target_link_libraries(shapesac_table_plane PRIVATE shapesac::shapesac shapesac::io shapesac_dev_flags CLI11::CLI11
                      nlohmann_json::nlohmann_json)

# Table 1 over four scenes drawn in memory: MSAC finds all four tables, and an
# unreadable --evaluate folder fails with a message naming it.
if(SHAPESAC_BUILD_TESTS)
  add_test(NAME example_table_plane_simulate COMMAND shapesac_table_plane --simulate 4 --sim-seed 2026 --approaches msac)
  set_tests_properties(example_table_plane_simulate PROPERTIES
    PASS_REGULAR_EXPRESSION "MSAC \\+ constraints +4 +100\\.0%")
  add_test(NAME example_table_plane_missing_folder
           COMMAND shapesac_table_plane --evaluate ${CMAKE_CURRENT_BINARY_DIR}/no_such_folder)
  set_tests_properties(example_table_plane_missing_folder PROPERTIES
    PASS_REGULAR_EXPRESSION "no_such_folder is not a folder")
endif()
