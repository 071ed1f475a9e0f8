<!-- shapesac_node on one PointCloud2 topic (docs/ros.md):
       export ROS_PACKAGE_PATH=$PWD/build/examples/ros:$ROS_PACKAGE_PATH
       roslaunch examples/ros/shapesac.launch cloud:=/camera/depth/points pipeline:=objects
     The node's private parameters have the command-line tool's flag names with '_' for '-'. -->
<launch>
  <arg name="cloud" default="/camera/depth/points"/>
  <arg name="imu" default="/imu"/>
  <arg name="pipeline" default="objects"/>
  <arg name="name" default="shapesac"/>
  <node name="$(arg name)" pkg="shapesac_ros" type="shapesac_node" output="screen">
    <remap from="cloud" to="$(arg cloud)"/>
    <remap from="imu" to="$(arg imu)"/>
    <param name="pipeline" value="$(arg pipeline)"/>
  </node>
</launch>
