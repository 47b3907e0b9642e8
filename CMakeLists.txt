# SPDX-License-Identifier: MIT
cmake_minimum_required(VERSION 3.16)

# The version lives in one place: include/asee/version.hpp.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/asee/version.hpp" _asee_version_hpp)
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define ASEE_VERSION_${_part} ([0-9]+)" _m "${_asee_version_hpp}")
  set(_asee_${_part} "${CMAKE_MATCH_1}")
endforeach()
project(asee VERSION ${_asee_MAJOR}.${_asee_MINOR}.${_asee_PATCH} LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(ASEE_TOP_LEVEL ON)
else()
  set(ASEE_TOP_LEVEL OFF)
endif()

option(ASEE_BUILD_TESTS "Build the GoogleTest suite" ${ASEE_TOP_LEVEL})
option(ASEE_BUILD_EXAMPLES "Build the examples and the reference app" ${ASEE_TOP_LEVEL})
option(ASEE_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${ASEE_TOP_LEVEL})
option(ASEE_ENABLE_SANITIZERS "Build everything with AddressSanitizer and UBSan" OFF)
option(ASEE_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
# The library and its package need CMake 3.16 (Ubuntu 20.04, ROS Noetic); the test suite uses
# 3.18's file(ARCHIVE_EXTRACT), source properties by target directory and gtest discovery modes.
if(ASEE_BUILD_TESTS AND CMAKE_VERSION VERSION_LESS 3.18)
  message(WARNING "asee: CMake ${CMAKE_VERSION} is older than 3.18: the test suite is skipped "
                  "(the library, its package and the examples need 3.16)")
  set(ASEE_BUILD_TESTS OFF)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# ---- the library: header-only, C++17, Eigen only -------------------------------------------
add_library(asee INTERFACE)
add_library(asee::asee ALIAS asee)
target_include_directories(asee INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(asee INTERFACE cxx_std_17)
target_link_libraries(asee INTERFACE Eigen3::Eigen)

# Opt-in precompiled instances (include/asee/core/instances.hpp): a small static library
# holding the heaviest pieces of the default pipeline, compiled once; its consumers get
# ASEE_USE_INSTANCES and see only their declarations (most of the compile time of a file that
# runs Pipeline<>: docs/performance.md). A compile definition only, no flags: it is built with
# the project's own, set below once they are defined.
add_library(asee_instances STATIC cmake/instances.cpp)
add_library(asee::instances ALIAS asee_instances)
set_target_properties(asee_instances PROPERTIES EXPORT_NAME instances POSITION_INDEPENDENT_CODE ON)
target_link_libraries(asee_instances PUBLIC asee)
target_compile_definitions(asee_instances PUBLIC ASEE_USE_INSTANCES)

# Opt-in two-thread stages (include/asee/parallel): the library plus the platform's threads.
find_package(Threads REQUIRED)
add_library(asee_parallel INTERFACE)
add_library(asee::parallel ALIAS asee_parallel)
set_target_properties(asee_parallel PROPERTIES EXPORT_NAME parallel)
target_link_libraries(asee_parallel INTERFACE asee Threads::Threads)

# Opt-in file readers (include/asee/io: PCD, PLY, .npy, the rig JSON): the library plus
# nlohmann_json, which parses the rig file. Without nlohmann_json there is no asee::io, and
# asee::asee is unchanged (Eigen only).
find_package(nlohmann_json 3.7 CONFIG QUIET)
if(nlohmann_json_FOUND)
  add_library(asee_io INTERFACE)
  add_library(asee::io ALIAS asee_io)
  set_target_properties(asee_io PROPERTIES EXPORT_NAME io)
  target_link_libraries(asee_io INTERFACE asee nlohmann_json::nlohmann_json)
else()
  message(STATUS "asee: nlohmann_json (>= 3.7) not found; no asee::io, its tests skipped")
endif()

# ---- project-wide flags for our own binaries (never pushed on consumers) --------------------
# No -march=native and nothing that changes Eigen's alignment: Debian's PCL is built without it.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# asee_own_flags: the warnings (and the sanitizers); asee_project_flags: those and the
# precompiled instances (asee::instances, above), linked as a consumer would. A test binary
# whose checks must see every line of the library compiled under its own definitions (the
# control tests: Eigen's malloc check, NaN-initialised matrices) takes asee_own_flags alone.
add_library(asee_own_flags INTERFACE)
target_compile_options(asee_own_flags INTERFACE -Wall -Wextra -Wpedantic)
if(ASEE_ENABLE_SANITIZERS)
  target_compile_options(asee_own_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                                                  -fno-sanitize-recover=undefined)
  target_link_options(asee_own_flags INTERFACE -fsanitize=address,undefined)
endif()
target_compile_options(asee_instances PRIVATE $<TARGET_PROPERTY:asee_own_flags,INTERFACE_COMPILE_OPTIONS>)
add_library(asee_project_flags INTERFACE)
target_link_libraries(asee_project_flags INTERFACE asee_own_flags asee_instances)

# The simulated rig (examples/sim) and the reference app's session and experiment headers
# (examples/app): header-only and build-time only, never installed. Tests, benchmarks and
# examples link this target rather than reaching into examples/ by include path.
add_library(asee_sim INTERFACE)
target_include_directories(asee_sim INTERFACE ${PROJECT_SOURCE_DIR}/examples)
target_link_libraries(asee_sim INTERFACE asee::asee)

# PCL is optional for the core; the adapter headers in include/asee/pcl need it.
# PCL's config pulls in VTK, whose Debian build needs MPI's imported targets; asee uses no
# PCL component that needs VTK, so keep VTK out.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON)
find_package(PCL 1.10 QUIET COMPONENTS common filters kdtree search features sample_consensus)
if(PCL_FOUND)
  message(STATUS "asee: PCL ${PCL_VERSION} found; building PCL adapter tests and the PCL reference chain")
endif()

# Open3D for the benchmark's second reference chain (benchmarks/open3d_reference_chain.hpp) and the
# test that it agrees with the PCL chain; optional, and only with PCL (the test compares the two).
# Open3D runs its loops with OpenMP; the chain calls omp_set_num_threads, so it links the OpenMP
# runtime (OpenMP_CXX_LIBRARIES, not the -fopenmp of OpenMP::OpenMP_CXX).
set(ASEE_OPEN3D OFF)
if(PCL_FOUND AND (ASEE_BUILD_BENCHMARKS OR ASEE_BUILD_TESTS))
  find_package(Open3D QUIET)
  if(Open3D_FOUND)
    find_package(OpenMP QUIET COMPONENTS CXX)
  endif()
  if(Open3D_FOUND AND OpenMP_CXX_FOUND)
    set(ASEE_OPEN3D ON)
    message(STATUS "asee: Open3D ${Open3D_VERSION} found; building BM_Frame/open3d_reference and its test")
  else()
    message(STATUS "asee: Open3D (with OpenMP) not found; no BM_Frame/open3d_reference, its test skipped")
  endif()
endif()

# libfranka for examples/franka: a user's install, else built here from the vendor tarball.
include(cmake/asee_franka.cmake)

if(ASEE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ASEE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ASEE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(ASEE_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND AND PCL_FOUND)
    add_subdirectory(benchmarks)
  else()
    message(STATUS "asee: Google Benchmark or PCL not found; benchmarks skipped")
  endif()
endif()

# ---- install and package ---------------------------------------------------------------------
install(TARGETS asee asee_parallel EXPORT aseeTargets)
install(DIRECTORY include/asee DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(ASEE_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/asee)
install(EXPORT aseeTargets NAMESPACE asee:: DESTINATION ${ASEE_CMAKE_DIR})
# asee::instances in its own export set: a compiled library, so aseeConfig.cmake loads it only
# for a consumer of the same pointer size (the version file stays ARCH_INDEPENDENT for the headers).
install(TARGETS asee_instances EXPORT aseeInstancesTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT aseeInstancesTargets NAMESPACE asee:: DESTINATION ${ASEE_CMAKE_DIR})
# asee::io in its own export set: aseeConfig.cmake loads it only when it finds nlohmann_json.
if(TARGET asee_io)
  install(TARGETS asee_io EXPORT aseeIoTargets)
  install(EXPORT aseeIoTargets NAMESPACE asee:: DESTINATION ${ASEE_CMAKE_DIR})
endif()
configure_package_config_file(cmake/aseeConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/aseeConfig.cmake
  INSTALL_DESTINATION ${ASEE_CMAKE_DIR})
# The headers fit any pointer size, so the version file must not check it (asee::instances
# does, in aseeConfig.cmake).
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/aseeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/aseeConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/aseeConfigVersion.cmake
  DESTINATION ${ASEE_CMAKE_DIR})
install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
