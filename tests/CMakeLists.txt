# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# asee_add_test(<name> SOURCES <files...> [PCL] [LIBS <libs...>])
# A few focused binaries; each TEST becomes one ctest entry.
function(asee_add_test name)
  cmake_parse_arguments(ARG "PCL" "" "SOURCES;LIBS" ${ARGN})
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
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

asee_add_test(asee_core_test SOURCES core/traits_test.cpp)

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

asee_add_test(asee_perception_test SOURCES perception/stages_test.cpp perception/filters_test.cpp
                                           perception/normals_test.cpp)
target_include_directories(asee_perception_test PRIVATE ${PROJECT_SOURCE_DIR}/examples)

asee_add_test(asee_io_test SOURCES io/npy_test.cpp io/pcd_test.cpp io/ply_test.cpp io/rig_json_test.cpp
                                   io/cloud_file_test.cpp io/robustness_test.cpp io/real_data_test.cpp)
# Oracle tests against PCL's own PCD reader/writer when PCL and its io library are installed.
# (The top-level find_package(PCL) does not ask for the io component; link it directly.)
if(PCL_FOUND)
  find_library(ASEE_PCL_IO_LIBRARY NAMES pcl_io)
endif()
if(PCL_FOUND AND ASEE_PCL_IO_LIBRARY)
  target_sources(asee_io_test PRIVATE io/pcd_pcl_oracle_test.cpp)
  target_include_directories(asee_io_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(asee_io_test PRIVATE ${ASEE_PCL_IO_LIBRARY} ${PCL_LIBRARIES})
else()
  message(STATUS "asee: PCL io not found; asee_io_test runs without the PCL oracle tests")
endif()
