# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# asee_add_test(<name> SOURCES <files...> [PCL] [LIBS <libs...>] [PREFIX <ctest name prefix>])
# A few focused binaries; each TEST becomes one ctest entry (named <PREFIX><Suite>.<Test>).
function(asee_add_test name)
  cmake_parse_arguments(ARG "PCL" "PREFIX" "SOURCES;LIBS" ${ARGN})
  if(ARG_PCL AND NOT PCL_FOUND)
    message(STATUS "asee: ${name} needs PCL; skipped")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE asee::asee asee_project_flags GTest::gtest GTest::gtest_main ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ASEE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ARG_PCL)
    target_include_directories(${name} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(${name} PRIVATE ${PCL_LIBRARIES})
  endif()
  set(_prefix_args)
  if(ARG_PREFIX)
    set(_prefix_args TEST_PREFIX "${ARG_PREFIX}")
  endif()
  gtest_discover_tests(${name} ${_prefix_args} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

asee_add_test(asee_core_test SOURCES core/traits_test.cpp)
asee_add_test(asee_control_test PREFIX "control." SOURCES control/laws_test.cpp control/kinematics_test.cpp
  control/shaper_test.cpp control/controller_test.cpp control/no_malloc_test.cpp)
# Eigen's allocation check must be live in this binary: EIGEN_RUNTIME_NO_MALLOC on every TU
# (one definition of Eigen's inline code) and NDEBUG removed so eigen_assert fires.
if(TARGET asee_control_test)
  target_compile_definitions(asee_control_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(asee_control_test PRIVATE -UNDEBUG)
endif()

# Packaging as a consumer sees it: install to a temporary prefix, then build and run
# tests/consumer with find_package(asee CONFIG REQUIRED).
add_test(NAME package.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DASEE_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DASEE_CONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DASEE_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_test
    -DASEE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT 600)
