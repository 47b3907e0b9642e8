<?xml version="1.0"?>
<!-- SPDX-License-Identifier: MIT -->
<!-- Lets roslaunch/rosrun find the asee nodes as package "asee_ros" (no catkin workspace). -->
<package format="2">
  <name>asee_ros</name>
  <version>0.1.0</version>
  <description>ROS 1 perception and control nodes of asee (A-SEE 2.0 robotic ultrasound).</description>
  <maintainer email="asee@example.invalid">asee</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>message_filters</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_msgs</depend>
  <depend>diagnostic_msgs</depend>
</package>
