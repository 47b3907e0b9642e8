# SPDX-License-Identifier: MIT
# libfranka for the Franka reference integration (examples/franka) and its tests.
#
#   1. A libfranka the user installed (find_package(Franka 0.9 CONFIG), 0.9 or newer).
#   2. Else, when ${ASEE_VENDOR_DIR}/libfranka-0.9.2.tar.gz exists: extracted into this build
#      folder and built + installed there at configure time (Release, no tests, no examples,
#      2 jobs; about 46 s of one core, done once: a prefix that already holds FrankaConfig.cmake
#      is reused).
#   3. Else: a status line, and no franka targets.
# Not used by the sanitizer build (it runs only the library's own tests) nor without examples.
#
# Sets ASEE_FRANKA_FOUND, ASEE_FRANKA_FROM_VENDOR (built here from the 0.9.2 tarball) and
# ASEE_FRANKA_SOURCE_DIR (the extracted 0.9.2 tree, whose test/ folder holds the MockServer;
# empty for a user's libfranka, whose protocol version the 0.9.2 MockServer may not speak).

set(ASEE_FRANKA_FOUND OFF)
set(ASEE_FRANKA_FROM_VENDOR OFF)
set(ASEE_FRANKA_SOURCE_DIR "")

set(_asee_vendor_default "${PROJECT_SOURCE_DIR}/../shared/vendor")
if(DEFINED ENV{ASEE_VENDOR_DIR} AND NOT "$ENV{ASEE_VENDOR_DIR}" STREQUAL "")
  set(_asee_vendor_default "$ENV{ASEE_VENDOR_DIR}")
endif()
set(ASEE_VENDOR_DIR "${_asee_vendor_default}" CACHE PATH
  "Unmodified third-party SDK sources (libfranka tarball, libfranka 0.21.2 rate limiting); env ASEE_VENDOR_DIR")
get_filename_component(ASEE_VENDOR_DIR "${ASEE_VENDOR_DIR}" ABSOLUTE)

if(ASEE_ENABLE_SANITIZERS OR NOT ASEE_BUILD_EXAMPLES)
  return()
endif()

set(_asee_deps "${CMAKE_BINARY_DIR}/_deps")
set(_asee_franka_src "${_asee_deps}/libfranka-0.9.2")
set(_asee_franka_build "${_asee_deps}/libfranka-build")
set(_asee_franka_prefix "${_asee_deps}/libfranka-prefix")
set(_asee_franka_log "${_asee_deps}/libfranka-build.log")

find_package(Franka 0.9 CONFIG QUIET)
# On a re-run Franka_DIR (cached) points at the copy built below: that is still the vendor one.
string(FIND "${Franka_DIR}" "${_asee_franka_prefix}/" _asee_own)
if(Franka_FOUND AND NOT _asee_own EQUAL 0)
  set(ASEE_FRANKA_FOUND ON)
  message(STATUS "asee: libfranka ${Franka_VERSION} found (${Franka_DIR}); building examples/franka")
  return()
endif()

set(_asee_franka_tarball "${ASEE_VENDOR_DIR}/libfranka-0.9.2.tar.gz")
if(NOT EXISTS "${_asee_franka_tarball}")
  message(STATUS "asee: no libfranka installed and no ${_asee_franka_tarball}; examples/franka skipped")
  return()
endif()

file(GLOB _asee_franka_config "${_asee_franka_prefix}/lib*/cmake/Franka/FrankaConfig.cmake")
if(NOT _asee_franka_config OR NOT EXISTS "${_asee_franka_src}/test/mock_server.cpp")
  string(TIMESTAMP _asee_t0 "%s" UTC)
  message(STATUS "asee: building libfranka 0.9.2 from ${_asee_franka_tarball} (once; log: ${_asee_franka_log})")
  file(REMOVE_RECURSE "${_asee_franka_src}" "${_asee_franka_build}" "${_asee_franka_prefix}")
  file(MAKE_DIRECTORY "${_asee_deps}")
  execute_process(COMMAND "${CMAKE_COMMAND}" -E tar xzf "${_asee_franka_tarball}"
    WORKING_DIRECTORY "${_asee_deps}" RESULT_VARIABLE _asee_rv)
  set(_asee_gen_args -G "${CMAKE_GENERATOR}")
  if(CMAKE_MAKE_PROGRAM)
    list(APPEND _asee_gen_args "-DCMAKE_MAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
  endif()
  file(WRITE "${_asee_franka_log}" "")
  # One step of the sub-build; later steps are skipped once one fails.
  macro(_asee_franka_step name)
    if(_asee_rv EQUAL 0)
      set(_asee_step_name ${name})
      execute_process(COMMAND ${ARGN} RESULT_VARIABLE _asee_rv OUTPUT_VARIABLE _asee_out ERROR_VARIABLE _asee_out)
      file(APPEND "${_asee_franka_log}" "---- ${name}\n${_asee_out}")
    endif()
  endmacro()
  _asee_franka_step(configure "${CMAKE_COMMAND}" -S "${_asee_franka_src}" -B "${_asee_franka_build}"
    ${_asee_gen_args} -Wno-dev -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTS=OFF -DBUILD_EXAMPLES=OFF
    "-DCMAKE_INSTALL_PREFIX=${_asee_franka_prefix}" "-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}"
    -DCMAKE_POLICY_VERSION_MINIMUM=3.5)
  _asee_franka_step(build "${CMAKE_COMMAND}" --build "${_asee_franka_build}" --parallel 2)
  _asee_franka_step(install "${CMAKE_COMMAND}" --install "${_asee_franka_build}")
  string(TIMESTAMP _asee_t1 "%s" UTC)
  math(EXPR _asee_dt "${_asee_t1} - ${_asee_t0}")
  if(NOT _asee_rv EQUAL 0)
    message(WARNING "asee: building libfranka 0.9.2 failed at '${_asee_step_name}' after ${_asee_dt} s "
                    "(needs libpoco-dev and libeigen3-dev; see ${_asee_franka_log}); examples/franka skipped")
    file(REMOVE_RECURSE "${_asee_franka_prefix}")
    return()
  endif()
  message(STATUS "asee: libfranka 0.9.2 built and installed into ${_asee_franka_prefix} in ${_asee_dt} s")
  file(REMOVE_RECURSE "${_asee_franka_build}")  # objects are not needed once installed
endif()

find_package(Franka 0.9 CONFIG REQUIRED PATHS "${_asee_franka_prefix}" NO_DEFAULT_PATH)
set(ASEE_FRANKA_FOUND ON)
set(ASEE_FRANKA_FROM_VENDOR ON)
set(ASEE_FRANKA_SOURCE_DIR "${_asee_franka_src}")
message(STATUS "asee: libfranka ${Franka_VERSION} from the vendor tarball (${Franka_DIR}); building examples/franka")
