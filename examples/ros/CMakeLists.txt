# SPDX-License-Identifier: MIT
# ROS 1 nodes (Debian's ROS packages, plain CMake, no catkin workspace): asee_perception_node,
# asee_control_node, and the roscore integration test. Skipped, with one status line, when
# roscpp, message_filters or the message headers are missing.
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ASEE_ROSCPP QUIET IMPORTED_TARGET roscpp message_filters)
endif()
set(_asee_ros_missing)
if(NOT ASEE_ROSCPP_FOUND)
  list(APPEND _asee_ros_missing "roscpp/message_filters (pkg-config)")
endif()
foreach(_hdr sensor_msgs/PointCloud2.h sensor_msgs/Joy.h sensor_msgs/JointState.h geometry_msgs/Vector3Stamped.h
             geometry_msgs/WrenchStamped.h geometry_msgs/TwistStamped.h std_msgs/String.h std_msgs/Float64MultiArray.h
             diagnostic_msgs/DiagnosticArray.h)
  string(MAKE_C_IDENTIFIER "${_hdr}" _var)
  find_path(ASEE_ROS_${_var}_DIR ${_hdr})
  if(NOT ASEE_ROS_${_var}_DIR)
    list(APPEND _asee_ros_missing "${_hdr}")
  endif()
endforeach()
if(_asee_ros_missing)
  string(REPLACE ";" ", " _m "${_asee_ros_missing}")
  message(STATUS "asee: ROS not found (${_m}); ROS nodes and ros.* tests skipped")
  return()
endif()
message(STATUS "asee: ROS (roscpp ${ASEE_ROSCPP_roscpp_VERSION}) found; building asee_perception_node, asee_control_node")

function(asee_add_ros_executable name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE asee::asee asee_project_flags PkgConfig::ASEE_ROSCPP)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  # ROS headers are third-party: no -Wpedantic noise from them.
  get_target_property(_inc PkgConfig::ASEE_ROSCPP INTERFACE_INCLUDE_DIRECTORIES)
  if(_inc)
    target_include_directories(${name} SYSTEM PRIVATE ${_inc})
  endif()
endfunction()

asee_add_ros_executable(asee_perception_node perception_node.cpp)
asee_add_ros_executable(asee_control_node control_node.cpp)

# roslaunch finds the nodes as package "asee_ros": this directory of the build tree holds the
# executables, package.xml and the launch file (ROS_PACKAGE_PATH=<build>/examples/ros).
configure_file(package.xml ${CMAKE_CURRENT_BINARY_DIR}/package.xml COPYONLY)
configure_file(launch/asee.launch ${CMAKE_CURRENT_BINARY_DIR}/launch/asee.launch COPYONLY)

if(ASEE_BUILD_TESTS)
  # The in-place PointCloud2 reader: no roscore needed.
  find_package(GTest REQUIRED)
  include(GoogleTest)
  asee_add_ros_executable(asee_ros_view_test point_cloud2_view_test.cpp)
  target_link_libraries(asee_ros_view_test PRIVATE asee_sim)
  target_include_directories(asee_ros_view_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(asee_ros_view_test PRIVATE GTest::gtest GTest::gtest_main)
  gtest_discover_tests(asee_ros_view_test TEST_PREFIX "ros." DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
  # The control node's input helpers: a perception frame from two topics, q by joint name.
  asee_add_ros_executable(asee_ros_frames_test perception_frames_test.cpp)
  target_link_libraries(asee_ros_frames_test PRIVATE GTest::gtest GTest::gtest_main)
  gtest_discover_tests(asee_ros_frames_test TEST_PREFIX "ros." DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)

  find_program(ASEE_ROSCORE roscore)
  find_program(ASEE_ROSLAUNCH roslaunch)
  if(NOT ASEE_ROSCORE OR NOT ASEE_ROSLAUNCH)
    message(STATUS "asee: roscore/roslaunch not found (Debian: ros-core); ros.integration_roscore* skipped")
    return()
  endif()
  # The driver renders the simulated rig (examples/sim, tests/support).
  asee_add_ros_executable(asee_ros_test_driver test_driver.cpp)
  find_package(Threads REQUIRED)
  target_link_libraries(asee_ros_test_driver PRIVATE asee_sim Threads::Threads)
  target_include_directories(asee_ros_test_driver PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  # The whole scan against a real roscore: the Panda on the Cartesian path, and the FR3 (its
  # position-dependent joint speed bounds) on the joint path.
  foreach(_run "roscore;panda;cartesian" "roscore_fr3_joint;fr3;joint")
    list(GET _run 0 _name)
    list(GET _run 1 _robot)
    list(GET _run 2 _path)
    add_test(NAME ros.integration_${_name}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_integration_test.sh
        ${ASEE_ROSCORE} ${ASEE_ROSLAUNCH} ${CMAKE_CURRENT_BINARY_DIR} $<TARGET_FILE:asee_ros_test_driver> ${_robot} ${_path})
    set_tests_properties(ros.integration_${_name} PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  endforeach()
endif()
