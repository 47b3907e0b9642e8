<?xml version="1.0"?>
<!-- SPDX-License-Identifier: MIT -->
<!-- asee: perception and control nodes with every parameter at the library default (units in
     brackets). One machine: roslaunch asee_ros asee.launch (ROS_PACKAGE_PATH=<build>/examples/ros).
     Two machines: set perception_machine / control_machine to names declared below (machine tags),
     or start each node with its own launch on its own host (docs/ros.md). -->
<launch>
  <arg name="perception_machine" default=""/>
  <arg name="control_machine" default=""/>
  <arg name="estimator" default="tip"/>          <!-- "tip" or "paper" -->
  <arg name="autostart" default="false"/>        <!-- true: land at once; false: wait for asee/request "start" -->
  <arg name="robot" default="panda"/>            <!-- "panda", "fr3" or "iiwa14" -->
  <arg name="path" default="cartesian"/>         <!-- the command the robot takes: "cartesian" or "joint" -->
  <!-- The session's freshness bounds, at the library's defaults (libfranka's 1 kHz state). Over
       ROS, set them to about three periods of your joint_states and wrench publishers (docs/ros.md). -->
  <arg name="q_timeout" default="0.005"/>        <!-- [s] -->
  <arg name="q_frozen_motion" default="0.002"/>  <!-- [rad] -->
  <arg name="force_timeout" default="0.01"/>     <!-- [s] -->
  <arg name="force_lost" default="0.1"/>         <!-- [s] -->

  <!-- Machine tags for a two-machine set-up (uncomment and edit; the env-loader script must
       source the same ROS environment and export ROS_IP on the remote host):
  <machine name="perception_pc" address="192.168.1.10" user="asee" env-loader="/opt/asee/env.sh"/>
  <machine name="control_pc" address="192.168.1.20" user="asee" env-loader="/opt/asee/env.sh"/>
  -->

  <node pkg="asee_ros" type="asee_perception_node" name="asee_perception" output="screen"
        machine="$(arg perception_machine)">
    <!-- rig: a_T_b maps points from b into a, 16 numbers row-major [m] -->
    <rosparam param="cam1_T_cam2">[1, 0, 0, 0,  0, 1, 0, 0.12544,  0, 0, 1, 0,  0, 0, 0, 1]</rosparam>
    <rosparam param="cam1_T_probe">[-0.9997596514674911, 0.01895868516356237, -0.011009430251793509, 0.003494285383665675,
                                    -0.019020413904005103, -0.9998038049115955, 0.005529515278539474, 0.04646526225586623,
                                    -0.010902437916377784, 0.005737590187891416, 0.9999241055731759, 0.17898964143239388,
                                    0, 0, 0, 1]</rosparam>
    <param name="z_crop/z_min" value="0.02"/>                 <!-- [m] -->
    <param name="z_crop/z_max" value="0.25"/>                 <!-- [m] -->
    <param name="downsample/max_points" value="35000"/>       <!-- per camera [points] -->
    <rosparam param="probe_exclusion/box_min_probe">[-0.035, -0.015, -0.25]</rosparam>  <!-- [m] -->
    <rosparam param="probe_exclusion/box_max_probe">[0.035, 0.015, 0.001]</rosparam>    <!-- [m] -->
    <param name="voxel_grid/leaf" value="0.004"/>             <!-- [m] -->
    <param name="outlier_removal/k" value="50"/>              <!-- [points] -->
    <param name="outlier_removal/std_mul" value="1.0"/>       <!-- [1] -->
    <param name="estimator/method" value="$(arg estimator)"/>
    <param name="roi/half_x" value="0.05"/>                   <!-- [m] -->
    <param name="roi/half_y" value="0.05"/>                   <!-- [m] -->
    <param name="roi/min_points" value="300"/>                <!-- [points] -->
    <param name="sync/queue_size" value="5"/>                 <!-- [messages] -->
    <param name="sync/max_interval" value="0.02"/>            <!-- [s] -->
  </node>

  <node pkg="asee_ros" type="asee_control_node" name="asee_control" output="screen"
        machine="$(arg control_machine)">
    <param name="autostart" value="$(arg autostart)"/>
    <param name="robot" value="$(arg robot)"/>
    <param name="path" value="$(arg path)"/>
    <param name="session/q_timeout" value="$(arg q_timeout)"/>              <!-- [s] -->
    <param name="session/q_frozen_motion" value="$(arg q_frozen_motion)"/>  <!-- [rad] -->
    <param name="session/force_timeout" value="$(arg force_timeout)"/>      <!-- [s] -->
    <param name="session/force_lost" value="$(arg force_lost)"/>            <!-- [s] -->
    <param name="session/perception_hold" value="0.25"/>      <!-- [s] -->
    <param name="session/perception_lost" value="1.0"/>       <!-- [s] -->
    <param name="session/travel_box" value="0.15"/>           <!-- [m] -->
    <param name="session/leave_clearance" value="0.01"/>      <!-- [m] -->
    <param name="session/stall_time" value="2.0"/>            <!-- [s] -->
    <param name="session/return_max_speed" value="0.05"/>     <!-- [m/s] -->
    <param name="session/return_max_rot" value="0.1"/>        <!-- [rad/s] -->
    <param name="moving_average/window" value="7"/>           <!-- [samples] -->
    <param name="orientation/kp" value="4.0"/>                <!-- [1/s] -->
    <param name="orientation/kd" value="0.05"/>               <!-- [-] -->
    <param name="orientation/max_rate" value="1.0"/>          <!-- [rad/s] -->
    <param name="force/force_ref" value="3.5"/>               <!-- [N] -->
    <param name="force/kp_landing" value="0.5"/>              <!-- [1/s] -->
    <param name="force/kp_scanning" value="0.0015"/>          <!-- [m/(N s)] -->
    <param name="force/smoothing" value="0.5"/>               <!-- [-] -->
    <param name="force/contact_force" value="1.0"/>           <!-- [N] -->
    <param name="force/max_speed" value="0.05"/>              <!-- [m/s] -->
    <param name="teleop/dead_zone" value="0.1"/>              <!-- [-] -->
    <param name="teleop/max_slide_speed" value="0.02"/>       <!-- [m/s] -->
    <param name="teleop/max_twist_rate" value="0.3"/>         <!-- [rad/s] -->
    <param name="safety/force_cap" value="10.0"/>             <!-- [N] -->
    <param name="safety/max_linear_speed" value="0.05"/>      <!-- [m/s] -->
    <param name="safety/max_angular_speed" value="1.0"/>      <!-- [rad/s] -->
    <param name="safety/normal_timeout" value="0.2"/>         <!-- [s] -->
    <param name="safety/force_timeout" value="0.1"/>          <!-- [s] -->
  </node>
</launch>
