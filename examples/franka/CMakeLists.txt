# SPDX-License-Identifier: MIT
# examples/franka: the reference integration for a real rig (target asee_franka, against
# libfranka), and its tests, all named franka.*:
#   franka.mock.*               the example's 1 kHz callback inside franka::Robot::control against
#                               libfranka 0.9.2's own MockServer (test/ of the vendor tarball) on
#                               127.0.0.1: every command a fixed point of 0.9.2's limitRate
#   franka.fr3_rate_limiting.*  JointSpaceShaper with fr3_model() against libfranka 0.21.2's
#                               own limitRate (vendor sources, compiled alone: no libfranka)
# No PCL in these translation units.

set(_asee_fr3_rl "${ASEE_VENDOR_DIR}/libfranka-0.21.2-rate-limiting")

if(ASEE_BUILD_TESTS AND NOT ASEE_ENABLE_SANITIZERS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  if(EXISTS "${_asee_fr3_rl}/src/rate_limiting.cpp")
    add_executable(asee_franka_fr3_rate_limiting_test test/fr3_rate_limiting_test.cpp "${_asee_fr3_rl}/src/rate_limiting.cpp")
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
