# shapesac_custom_policy: a user-defined scorer (truncated_l1.hpp) and model
# (floor_height.hpp), each in one file, fitted through the engine and the
# run-time facade by name. tests/unit/custom_policy.cpp checks them.
add_executable(shapesac_custom_policy main.cpp)
target_link_libraries(shapesac_custom_policy PRIVATE shapesac::shapesac shapesac_dev_flags)

if(SHAPESAC_BUILD_TESTS)
  add_test(NAME example_custom_policy COMMAND shapesac_custom_policy --seed 7)
  set_tests_properties(example_custom_policy PROPERTIES
    PASS_REGULAR_EXPRESSION "engine  l1sac  FloorHeight  h = 0\\.80[0-9]* m.*registry: ransac, msac, mlesac, lmeds, prosac or l1sac")
endif()
