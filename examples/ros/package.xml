<?xml version="1.0"?>
<!-- Lets rosrun and roslaunch find shapesac_node in the build folder: CMake
     copies this file beside the executable (build/examples/ros); put that
     folder on ROS_PACKAGE_PATH (docs/ros.md). -->
<package format="2">
  <name>shapesac_ros</name>
  <version>0.1.0</version>
  <description>shapesac_node: the shapesac pipelines (table plane, tabletop objects, ground normal, planes) on PointCloud2 topics.</description>
  <maintainer email="shapesac@example.org">shapesac</maintainer>
  <license>BSD-3-Clause</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>shape_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_msgs</depend>
  <depend>diagnostic_msgs</depend>
</package>
