# SPDX-License-Identifier: MIT
# Example apps. sim/ holds the simulated A-SEE 2.0 rig (example-side code, not the library).
# The command-line tools parse their options with CLI11 (Debian: libcli11-dev, header-only) and
# write their JSON with nlohmann_json (nlohmann-json3-dev); the library itself needs neither.
find_package(CLI11 2.1 CONFIG REQUIRED)
if(NOT TARGET asee::io)
  message(FATAL_ERROR "asee: the example tools need nlohmann_json (Debian: nlohmann-json3-dev); "
                      "install it or configure with -DASEE_BUILD_EXAMPLES=OFF")
endif()

function(asee_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE asee::asee asee_sim asee_project_flags)
endfunction()

asee_add_example(asee_demo asee_demo.cpp)
target_link_libraries(asee_demo PRIVATE CLI11::CLI11)
asee_add_example(asee_reference_app asee_reference_app.cpp)
target_compile_definitions(asee_reference_app PRIVATE ASEE_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/plot_figures.py")
find_package(Threads REQUIRED)
target_link_libraries(asee_reference_app PRIVATE Threads::Threads CLI11::CLI11 nlohmann_json::nlohmann_json)
# asee_handeye FILE: Park–Martin eye-in-hand calibration from a text file of pose pairs.
asee_add_example(asee_handeye asee_handeye.cpp)
target_link_libraries(asee_handeye PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json)
# asee_normal --cam1 FILE [--cam2 FILE] --rig RIG.json: the perception pipeline on recorded captures.
asee_add_example(asee_normal asee_normal.cpp)
target_link_libraries(asee_normal PRIVATE asee::io CLI11::CLI11)

# asee_custom_stage: a pipeline with a voxel grid and a normal estimator of the user's own
# (custom_stage/), whose settings come out as its flags; on a synthetic frame pair.
asee_add_example(asee_custom_stage asee_custom_stage.cpp)
target_link_libraries(asee_custom_stage PRIVATE CLI11::CLI11)

# asee_settings: every setting from its one description; docs/settings.md is its output.
asee_add_example(asee_settings asee_settings.cpp)
target_link_libraries(asee_settings PRIVATE CLI11::CLI11)
set(_asee_settings_doc -DBIN=$<TARGET_FILE:asee_settings> -DDOC=${PROJECT_SOURCE_DIR}/docs/settings.md)
add_custom_target(settings_doc
  COMMAND ${CMAKE_COMMAND} ${_asee_settings_doc} -DMODE=write -P ${PROJECT_SOURCE_DIR}/cmake/settings_doc.cmake
  DEPENDS asee_settings COMMENT "Writing docs/settings.md from the settings' description" VERBATIM)
if(ASEE_BUILD_TESTS AND NOT ASEE_LIBRARY_TESTS_ONLY)
  add_test(NAME docs.settings_current
           COMMAND ${CMAKE_COMMAND} ${_asee_settings_doc} -DMODE=check -P ${PROJECT_SOURCE_DIR}/cmake/settings_doc.cmake)
  # The launch file types the defaults for its users to edit; they must be the library's.
  add_test(NAME docs.launch_defaults
           COMMAND asee_settings --check-launch ${CMAKE_CURRENT_SOURCE_DIR}/ros/launch/asee.launch)
endif()

# ROS 1 nodes; built only when Debian's ROS packages are found (see examples/ros/CMakeLists.txt).
add_subdirectory(ros)

# The reference integration for a real Franka rig (libfranka, see cmake/asee_franka.cmake) and
# its tests against libfranka's own MockServer and rate limiters.
add_subdirectory(franka)
