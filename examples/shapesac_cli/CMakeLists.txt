# shapesac: the command-line tool — fit / table / objects / ground /
# simulate on PCD, PLY, KITTI .bin and 16-bit PNG/PGM depth images, JSON on
# stdout with --json. Needs shapesac::io, CLI11 and nlohmann-json (Debian
# libcli11-dev, nlohmann-json3-dev); see docs/cli.md.
if(NOT TARGET shapesac::io)
  message(STATUS "shapesac (command-line tool) skipped: needs shapesac::io")
  return()
endif()
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3 CONFIG QUIET)
if(NOT TARGET CLI11::CLI11 OR NOT TARGET nlohmann_json::nlohmann_json)
  message(STATUS "shapesac (command-line tool) skipped: needs libcli11-dev and nlohmann-json3-dev")
  return()
endif()

add_executable(shapesac_cli
  main.cpp
  input_loading.cpp
  json_writing.cpp
  drawing.cpp
  cli_arguments.cpp
  fit_command.cpp
  table_command.cpp
  objects_command.cpp
  ground_command.cpp
  shapes_command.cpp
  simulate_command.cpp)
target_link_libraries(shapesac_cli PRIVATE shapesac::shapesac shapesac::io CLI11::CLI11 nlohmann_json::nlohmann_json shapesac_dev_flags)
# The library is target `shapesac`; the program keeps the name on disk.
set_target_properties(shapesac_cli PROPERTIES OUTPUT_NAME shapesac)
target_compile_definitions(shapesac_cli PRIVATE SHAPESAC_VERSION="${PROJECT_VERSION}")
install(TARGETS shapesac_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# Tests: a doctest program that writes inputs with known truth, runs the
# binary and checks its exit codes, stderr and JSON against that truth.
if(SHAPESAC_BUILD_TESTS)
  find_package(doctest QUIET)
  if(TARGET doctest::doctest)
    add_executable(shapesac_cli_tests tests/cli_test.cpp)
    target_link_libraries(shapesac_cli_tests PRIVATE shapesac::shapesac shapesac::io nlohmann_json::nlohmann_json doctest::doctest
                          shapesac_dev_flags)
    target_compile_definitions(shapesac_cli_tests PRIVATE SHAPESAC_CLI_BINARY="$<TARGET_FILE:shapesac_cli>"
                               SHAPESAC_DATA_DIR="${SHAPESAC_DATA_DIR}")
    target_include_directories(shapesac_cli_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/real_data.hpp
    add_dependencies(shapesac_cli_tests shapesac_cli)
    # One CTest test per case, "cli/<case>"; a case without its real data reports Skipped.
    include(${PROJECT_SOURCE_DIR}/tests/support/doctest_discovery.cmake)
    shapesac_discover_doctest_cases(shapesac_cli_tests PREFIX cli WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    # The plain contract of the tool, without the checker: help exits 0, a
    # bad flag and a missing file exit non-zero.
    add_test(NAME cli_help COMMAND shapesac_cli --help)
    add_test(NAME cli_bad_flag COMMAND shapesac_cli fit --model plane --no-such-flag x.ply)
    add_test(NAME cli_missing_file COMMAND shapesac_cli table /nonexistent/frame.png)
    set_tests_properties(cli_bad_flag cli_missing_file PROPERTIES WILL_FAIL TRUE)
  endif()
endif()
