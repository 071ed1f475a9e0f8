# examples/ros — shapesac_node, the ROS 1 node (docs/ros.md), and its
# integration test against a real rosmaster and a recorded bag. Built only
# where Debian's ROS 1 packages are found (pkg-config: roscpp and the message
# packages); everything but the subscription glue is the library's
# shapesac/adapters/ros_node_core.hpp, tested without ROS in tests/io/.
# The CTest test ros_integration reports Skipped where ROS is absent.
set(_ros_skip "")
find_package(PkgConfig QUIET)
find_package(nlohmann_json 3 CONFIG QUIET)
if(SHAPESAC_SANITIZE)
  # roscpp and Boost are not instrumented: ThreadSanitizer would report their
  # internals, and the node's own threading is the core's, tested under TSan.
  set(_ros_skip "not built under SHAPESAC_SANITIZE")
elseif(NOT TARGET shapesac::io OR NOT TARGET nlohmann_json::nlohmann_json)
  set(_ros_skip "needs shapesac::io and nlohmann-json3-dev")
elseif(NOT PKG_CONFIG_FOUND)
  set(_ros_skip "needs pkg-config to find ROS 1")
else()
  pkg_check_modules(SHAPESAC_ROS QUIET IMPORTED_TARGET roscpp sensor_msgs shape_msgs visualization_msgs std_msgs diagnostic_msgs)
  if(NOT SHAPESAC_ROS_FOUND)
    set(_ros_skip "ROS 1 not found (apt-get install libroscpp-dev libsensor-msgs-dev libshape-msgs-dev libvisualization-msgs-dev libstd-msgs-dev libdiagnostic-msgs-dev python3-rosbag python3-rosmaster)")
  endif()
endif()

if(NOT _ros_skip)
  find_package(Threads REQUIRED)
  add_executable(shapesac_node shapesac_node.cpp)
  target_link_libraries(shapesac_node PRIVATE shapesac::shapesac shapesac::io nlohmann_json::nlohmann_json PkgConfig::SHAPESAC_ROS Threads::Threads
                        shapesac_dev_flags)
  install(TARGETS shapesac_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # rosrun / roslaunch find the node through this package manifest beside it.
  configure_file(package.xml ${CMAKE_CURRENT_BINARY_DIR}/package.xml COPYONLY)
  message(STATUS "shapesac_node (ROS 1): building")
else()
  message(STATUS "shapesac_node (ROS 1) skipped: ${_ros_skip}")
endif()

if(SHAPESAC_BUILD_TESTS)
  find_program(SHAPESAC_ROSMASTER rosmaster)
  # Optional: with roslaunch (python3-roslaunch) the test starts one node from the launch file.
  find_program(SHAPESAC_ROSLAUNCH roslaunch)
  if(NOT SHAPESAC_ROSLAUNCH)
    set(SHAPESAC_ROSLAUNCH "")
  endif()
  find_program(SHAPESAC_ROSBAG_PLAY play PATHS /usr/lib/rosbag /opt/ros/noetic/lib/rosbag NO_DEFAULT_PATH)
  find_program(SHAPESAC_ROSBAG_RECORD record PATHS /usr/lib/rosbag /opt/ros/noetic/lib/rosbag NO_DEFAULT_PATH)
  if(NOT _ros_skip AND (NOT SHAPESAC_ROSMASTER OR NOT SHAPESAC_ROSBAG_PLAY OR NOT SHAPESAC_ROSBAG_RECORD))
    set(_ros_skip "needs rosmaster and rosbag's play and record (apt-get install python3-rosmaster python3-rosbag)")
  endif()
  if(NOT _ros_skip)
    add_executable(shapesac_ros_integration ros_integration.cpp)
    target_link_libraries(shapesac_ros_integration PRIVATE shapesac::shapesac shapesac::io nlohmann_json::nlohmann_json PkgConfig::SHAPESAC_ROS
                          Threads::Threads shapesac_dev_flags)
    add_test(NAME ros_integration
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run_integration_test.sh $<TARGET_FILE:shapesac_node> $<TARGET_FILE:shapesac_ros_integration>
                     ${SHAPESAC_ROSMASTER} ${SHAPESAC_ROSBAG_RECORD} ${SHAPESAC_ROSBAG_PLAY} ${CMAKE_CURRENT_BINARY_DIR}/ros_integration
                     "${SHAPESAC_ROSLAUNCH}" ${CMAKE_CURRENT_SOURCE_DIR}/shapesac.launch)
  else()
    add_test(NAME ros_integration COMMAND sh -c "echo 'ros_integration skipped: ${_ros_skip}'; exit 77")
  endif()
  # Alone: its 30 Hz no-drop check must not share the cores with other tests.
  set_tests_properties(ros_integration PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 RUN_SERIAL TRUE LABELS ros)
endif()
