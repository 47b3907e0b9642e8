# SPDX-License-Identifier: MIT
# examples/franka: the reference integration for a real rig (target asee_franka, against
# libfranka), and its tests, all named franka.*:
#   franka.mock.*               the example's 1 kHz callback inside franka::Robot::control against
#                               libfranka 0.9.2's own MockServer (test/ of the vendor tarball) on
#                               127.0.0.1: every command a fixed point of 0.9.2's limitRate
#   franka.unit.*               mailbox, command line, RobotState conversions
#   franka.cli.*                asee_franka's bad arguments: one line, exit 1
#   franka.fr3_rate_limiting.*  JointSpaceShaper with fr3_model() against libfranka 0.21.2's
#                               own limitRate (vendor sources, compiled alone: no libfranka)
# No PCL in these translation units.

set(_asee_fr3_rl "${ASEE_VENDOR_DIR}/libfranka-0.21.2-rate-limiting")
if(ASEE_BUILD_TESTS AND NOT ASEE_ENABLE_SANITIZERS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# ---- the example (needs libfranka) ---------------------------------------------------------
if(ASEE_FRANKA_FOUND)
  find_package(Threads REQUIRED)
  add_executable(asee_franka asee_franka.cpp)
  target_include_directories(asee_franka PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(asee_franka PRIVATE asee::asee asee_sim asee_project_flags Franka::Franka Threads::Threads CLI11::CLI11)

  if(ASEE_BUILD_TESTS AND NOT ASEE_ENABLE_SANITIZERS)
    # Every test that listens on or connects to the robot's port 1337 on 127.0.0.1 takes this lock.
    set(_asee_port_lock RESOURCE_LOCK asee_franka_port_1337)

    add_executable(asee_franka_unit_test test/unit_test.cpp)
    target_include_directories(asee_franka_unit_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
    target_compile_definitions(asee_franka_unit_test PRIVATE ASEE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(asee_franka_unit_test PRIVATE asee::asee asee_sim asee_project_flags Franka::Franka Threads::Threads
                          CLI11::CLI11 GTest::gtest GTest::gtest_main)
    gtest_discover_tests(asee_franka_unit_test TEST_PREFIX "franka.unit." DISCOVERY_MODE PRE_TEST
                         DISCOVERY_TIMEOUT 60)

    # The command line: one stderr line and exit 1 for each bad input ("name|arg,arg,...|stderr regex").
    set(_asee_cli_cases
      "help|--help|"
      "no_ip|--cam1,@CLOUD@|--ip ADDRESS is required"
      "no_capture|--ip,127.0.0.1|--cam1 FILE is required"
      "bad_robot|--ip,127.0.0.1,--cam1,@CLOUD@,--robot,ur5|--robot: must be 'panda' or 'fr3', got 'ur5'"
      "bad_path|--ip,127.0.0.1,--cam1,@CLOUD@,--path,torque|--path: must be 'cartesian' or 'joint', got 'torque'"
      "missing_value|--ip|--ip: 1 required"
      "unknown_flag|--ip,127.0.0.1,--cam1,@CLOUD@,--speed,2|unknown option '--speed'"
      "bad_number|--ip,127.0.0.1,--cam1,@CLOUD@,--travel-box,1e9|--travel-box: expects a number in"
      "cam2_count|--ip,127.0.0.1,--cam1,@CLOUD@,--cam1,@CLOUD@,--cam2,@CLOUD@|--cam2 given 1 times, --cam1 2 times"
      "force_over_cap|--ip,127.0.0.1,--cam1,@CLOUD@,--force-ref,12|force/force_ref must be below safety/force_cap"
      "session_rule|--ip,127.0.0.1,--cam1,@CLOUD@,--perception-hold,1.5,--perception-lost,1|session/perception_lost must exceed session/perception_hold"
      "missing_capture|--ip,127.0.0.1,--cam1,/nonexistent/cam1.pcd|cannot open '/nonexistent/cam1.pcd': "
      "no_robot|--ip,127.0.0.1,--cam1,@CLOUD@|franka::Exception: ")
    foreach(_case IN LISTS _asee_cli_cases)
      string(FIND "${_case}" "|" _b1)
      string(SUBSTRING "${_case}" 0 ${_b1} _name)
      string(FIND "${_case}" "|" _b2 REVERSE)
      math(EXPR _s "${_b1} + 1")
      math(EXPR _l "${_b2} - ${_s}")
      string(SUBSTRING "${_case}" ${_s} ${_l} _args)
      math(EXPR _s "${_b2} + 1")
      string(SUBSTRING "${_case}" ${_s} -1 _regex)
      add_test(NAME franka.cli.${_name}
        COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:asee_franka> -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli/${_name}
          -DCASE=${_name} "-DARGS=${_args}" "-DEXPECT_STDERR=${_regex}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/test/run_cli.cmake)
    endforeach()
    # no_robot connects to 127.0.0.1:1337 and must find nothing there.
    set_tests_properties(franka.cli.no_robot PROPERTIES ${_asee_port_lock})

    # libfranka's own MockServer, compiled from the extracted 0.9.2 tree (never copied here). It
    # speaks 0.9.2's protocol version, so only with the libfranka built from that tarball.
    if(ASEE_FRANKA_FROM_VENDOR)
      find_package(Poco REQUIRED COMPONENTS Net Foundation)
      add_executable(asee_franka_mock_test test/franka_mock_test.cpp "${ASEE_FRANKA_SOURCE_DIR}/test/mock_server.cpp")
      target_include_directories(asee_franka_mock_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} "${PROJECT_SOURCE_DIR}/tests")
      target_include_directories(asee_franka_mock_test SYSTEM PRIVATE "${ASEE_FRANKA_SOURCE_DIR}/test"
                                 "${ASEE_FRANKA_SOURCE_DIR}/common/include")
      target_link_libraries(asee_franka_mock_test PRIVATE asee::asee asee_project_flags Franka::Franka Poco::Net
                            Poco::Foundation Threads::Threads GTest::gtest GTest::gtest_main)
      # mock_server.cpp is libfranka's code: its warnings are not ours.
      set_source_files_properties("${ASEE_FRANKA_SOURCE_DIR}/test/mock_server.cpp" PROPERTIES COMPILE_OPTIONS "-w")
      gtest_discover_tests(asee_franka_mock_test TEST_PREFIX "franka." DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                           PROPERTIES ${_asee_port_lock} TIMEOUT 120)
    else()
      message(STATUS "asee: libfranka not built from the vendor tarball; franka.mock tests (0.9.2 MockServer) skipped")
    endif()
  endif()
endif()

# ---- FR3 rate limiting: libfranka 0.21.2's own code, no libfranka needed ---------------------
if(ASEE_BUILD_TESTS AND NOT ASEE_ENABLE_SANITIZERS)
  if(EXISTS "${_asee_fr3_rl}/src/rate_limiting.cpp")
    add_executable(asee_franka_fr3_rate_limiting_test test/fr3_rate_limiting_test.cpp
                   "${_asee_fr3_rl}/src/rate_limiting.cpp")
    # Franka's headers first (vendor copy, read-only), as system headers: their warnings are not ours.
    target_include_directories(asee_franka_fr3_rate_limiting_test SYSTEM BEFORE PRIVATE "${_asee_fr3_rl}/include")
    target_include_directories(asee_franka_fr3_rate_limiting_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(asee_franka_fr3_rate_limiting_test PRIVATE asee::asee asee_project_flags GTest::gtest
                          GTest::gtest_main)
    gtest_discover_tests(asee_franka_fr3_rate_limiting_test TEST_PREFIX "franka." DISCOVERY_MODE PRE_TEST
                         DISCOVERY_TIMEOUT 60)
  else()
    message(STATUS "asee: ${_asee_fr3_rl} not found; franka.fr3_rate_limiting tests skipped")
  endif()
endif()
