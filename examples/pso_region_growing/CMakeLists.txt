# shapesac_pso_region_growing: paper 001's plane detector (PSO-seeded region
# growing over the simplified plane detector) on simulated SR-3000 frames or on
# organized PCD / 16-bit depth PNG files, and --evaluate DIR over a simulated
# SR-3000 dataset. Needs shapesac::io (PNG, PCD), nlohmann-json and CLI11.
if(NOT TARGET shapesac::io)
  message(STATUS "shapesac_pso_region_growing skipped: needs shapesac::io")
  return()
endif()
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3 CONFIG REQUIRED)
add_executable(shapesac_pso_region_growing main.cpp)
target_link_libraries(shapesac_pso_region_growing PRIVATE shapesac::shapesac shapesac::io shapesac_dev_flags nlohmann_json::nlohmann_json)
if(TARGET CLI11::CLI11)
  target_link_libraries(shapesac_pso_region_growing PRIVATE CLI11::CLI11)
endif()

# The example runs in the suite: three simulated SR-3000 frames of boxes on a
# table must give at least three planes (table and box faces) per frame, and
# a missing input file must fail with a message naming it.
if(SHAPESAC_BUILD_TESTS)
  add_test(NAME example_pso_region_growing
           COMMAND shapesac_pso_region_growing --frames 3 --seed 3 --out ${CMAKE_CURRENT_BINARY_DIR}/test_pictures)
  set_tests_properties(example_pso_region_growing PROPERTIES
    PASS_REGULAR_EXPRESSION "frame +2: +([3-9]|[1-9][0-9]) planes"
    FAIL_REGULAR_EXPRESSION "frame +[0-9]+: +[0-2] planes")
  add_test(NAME example_pso_region_growing_missing_input
           COMMAND shapesac_pso_region_growing --input ${CMAKE_CURRENT_BINARY_DIR}/no_such_frame.pcd)
  set_tests_properties(example_pso_region_growing_missing_input PROPERTIES
    PASS_REGULAR_EXPRESSION "no_such_frame.pcd")
endif()

# --evaluate on a small simulated SR-3000 set written by shapesac_simulate
# (a fixture): the table top must be found in all 4 scenes.
if(SHAPESAC_BUILD_TESTS)
  add_test(NAME example_pso_region_growing_dataset
           COMMAND $<TARGET_FILE:shapesac_simulate> --kind tabletop_tof --count 4 --seed 5
                   --out ${CMAKE_CURRENT_BINARY_DIR}/tof_dataset)
  set_tests_properties(example_pso_region_growing_dataset PROPERTIES FIXTURES_SETUP pso_tof_dataset)
  add_test(NAME example_pso_region_growing_evaluate
           COMMAND shapesac_pso_region_growing --evaluate ${CMAKE_CURRENT_BINARY_DIR}/tof_dataset --steps 2)
  set_tests_properties(example_pso_region_growing_evaluate PROPERTIES
    FIXTURES_REQUIRED pso_tof_dataset
    PASS_REGULAR_EXPRESSION "table +4 +[0-9.]+% +100\\.0%")
endif()
