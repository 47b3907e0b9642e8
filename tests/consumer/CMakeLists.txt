# SPDX-License-Identifier: MIT
# A downstream project: it only knows the installed package.
#   -DASEE_CONSUMER_EXPECT_IO=ON   asee::io must be there (nlohmann_json installed)
#   -DASEE_CONSUMER_EXPECT_IO=OFF  asee::io must not be (configure with
#                                  -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON): asee::asee alone
#   -DASEE_CONSUMER_PCL=ON         also consumer_pcl_stages through COMPONENTS pcl (needs PCL)
# consumer_app, consumer_pipeline and consumer_readme_session link the opt-in asee::instances (the
# package's heavy pieces precompiled); consumer_pcl_stages (every stage and the estimator),
# consumer_parallel and consumer_io are header-only (asee::asee), so both ways build.
cmake_minimum_required(VERSION 3.16)
project(asee_consumer LANGUAGES CXX)
option(ASEE_CONSUMER_EXPECT_IO "asee::io must be provided" ON)
option(ASEE_CONSUMER_PCL "build consumer_pcl_stages with asee::pcl" OFF)
find_package(asee 0.1 CONFIG REQUIRED)
# The umbrella header with Eigen only; its heavy bodies precompiled (asee::instances declares them),
# so this file checks what the header pulls in, not the fits' instantiation again.
add_executable(consumer_app main.cpp)
target_link_libraries(consumer_app PRIVATE asee::instances)
# The README's ScanSession snippet (package.readme_snippet checks the README holds these lines),
# linked as the README suggests for a real app: with the precompiled pieces (a quarter of the
# compile time).
add_executable(consumer_readme_session readme_session.cpp)
target_link_libraries(consumer_readme_session PRIVATE asee::instances)
# The opt-in two-thread stages through their own target.
add_executable(consumer_parallel parallel.cpp)
target_link_libraries(consumer_parallel PRIVATE asee::parallel)
# The opt-in file readers: asee::io exactly when nlohmann_json is found.
if(ASEE_CONSUMER_EXPECT_IO)
  if(NOT TARGET asee::io OR NOT asee_io_FOUND)
    message(FATAL_ERROR "consumer: asee::io missing although nlohmann_json is installed")
  endif()
  add_executable(consumer_io io.cpp)
  target_link_libraries(consumer_io PRIVATE asee::io)
elseif(TARGET asee::io)
  message(FATAL_ERROR "consumer: asee::io defined without nlohmann_json")
endif()
# The whole per-frame call with the precompiled instances.
if(NOT TARGET asee::instances OR NOT asee_instances_FOUND)
  message(FATAL_ERROR "consumer: asee::instances missing")
endif()
add_executable(consumer_pipeline pipeline.cpp)
target_link_libraries(consumer_pipeline PRIVATE asee::instances)
target_compile_definitions(consumer_pipeline PRIVATE ASEE_CONSUMER_EXPECT_INSTANCES)
if(NOT TARGET asee::asee OR NOT TARGET asee::parallel)
  message(FATAL_ERROR "consumer: asee::asee or asee::parallel missing")
endif()
# Every perception stage one by one on PCL clouds with holes, through the installed asee::pcl.
if(ASEE_CONSUMER_PCL)
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)  # PCL's config would pull in VTK, which asee::pcl never uses
  find_package(asee 0.1 CONFIG REQUIRED COMPONENTS pcl)
  add_executable(consumer_pcl_stages pcl_stages.cpp)
  target_link_libraries(consumer_pcl_stages PRIVATE asee::pcl)
endif()
