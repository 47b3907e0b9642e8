# SPDX-License-Identifier: MIT
# ctest driver for asee_franka's command line: cmake -DTOOL=... -DWORK_DIR=... -DCASE=<name>
#   "-DARGS=<arg,arg,...>" [-DEXPECT_STDERR=<regex>] -P run_cli.cmake
# In ARGS, @CLOUD@ stands for a small valid capture (ASCII PCD written into WORK_DIR).
# CASE help: exit 0 and the usage on stdout. Any other CASE: exit 1 with exactly one stderr line
# "asee_franka: ..." matching EXPECT_STDERR (the program may print progress on stdout first).
foreach(v TOOL WORK_DIR CASE)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_cli.cmake: ${v} not set")
  endif()
endforeach()
file(MAKE_DIRECTORY "${WORK_DIR}")
set(cloud "${WORK_DIR}/capture.pcd")
file(WRITE "${cloud}" "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
                      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 0.2\n0.01 0 0.2\n0 0.01 0.2\n")
string(REPLACE "," ";" args "${ARGS}")
string(REPLACE "@CLOUD@" "${cloud}" args "${args}")
execute_process(COMMAND "${TOOL}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 60)
if(CASE STREQUAL "help")
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^usage: asee_franka --ip ADDRESS")
    message(FATAL_ERROR "--help: exit ${rc}, stdout:\n${out}")
  endif()
  return()
endif()
if(NOT rc EQUAL 1)
  message(FATAL_ERROR "${CASE}: expected exit 1, got ${rc}\nstdout: ${out}\nstderr: ${err}")
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines n_lines)
if(NOT n_lines EQUAL 1 OR NOT err MATCHES "^asee_franka: ")
  message(FATAL_ERROR "${CASE}: expected one stderr line 'asee_franka: ...', got:\n${err}")
endif()
if(DEFINED EXPECT_STDERR AND NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "${CASE}: stderr does not match '${EXPECT_STDERR}':\n${err}")
endif()
message(STATUS "${CASE}: ${err}")
