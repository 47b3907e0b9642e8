# SPDX-License-Identifier: MIT
# ctest driver for asee_handeye: cmake -DTOOL=... -DFIXTURES=... -DWORK_DIR=... -DCASE=<name>
#   [-DEXPECT_STDERR=<regex>] -P run_handeye_tool.cmake
# CASE good: exit 0 and the JSON recovers the known X (checked by asee_handeye_fixtures check).
# CASE help: --help exits 0 and prints the usage.
# CASE no_file, two_files, bad_option: the command line is wrong (no FILE; good.txt and a second
# file; an unknown option before good.txt).
# Any other CASE: running on WORK_DIR/CASE.txt. Every case but good and help exits 1 with
# exactly one stderr line "asee_handeye: ..." matching EXPECT_STDERR.
foreach(v TOOL FIXTURES WORK_DIR CASE)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_handeye_tool.cmake: ${v} not set")
  endif()
endforeach()
set(dir "${WORK_DIR}/${CASE}")
file(REMOVE_RECURSE "${dir}")
file(MAKE_DIRECTORY "${dir}")
execute_process(COMMAND "${FIXTURES}" gen "${dir}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "fixture generation failed (${rc})")
endif()

if(CASE STREQUAL "help")
  execute_process(COMMAND "${TOOL}" --help RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "Usage: asee_handeye \\[OPTIONS\\] FILE" OR NOT out MATCHES "base_T_flange"
     OR NOT err STREQUAL "")
    message(FATAL_ERROR "--help: exit ${rc}, stdout:\n${out}\nstderr:\n${err}")
  endif()
  return()
endif()

if(CASE STREQUAL "no_file")
  set(args)
elseif(CASE STREQUAL "two_files")
  set(args "${dir}/good.txt" "${dir}/two_files.txt")
elseif(CASE STREQUAL "bad_option")
  set(args --bogus "${dir}/good.txt")
else()
  set(args "${dir}/${CASE}.txt")
endif()
execute_process(COMMAND "${TOOL}" ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(CASE STREQUAL "good")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "good file: exit ${rc}\nstderr: ${err}")
  endif()
  file(WRITE "${dir}/out.txt" "${out}")
  execute_process(COMMAND "${FIXTURES}" check "${dir}/good_expected.txt" "${dir}/out.txt" RESULT_VARIABLE rc
                  ERROR_VARIABLE cerr)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "good file: wrong result: ${cerr}\nstdout:\n${out}")
  endif()
  message(STATUS "good file: ${out}")
  return()
endif()

if(NOT rc EQUAL 1)
  message(FATAL_ERROR "${CASE}: expected exit 1, got ${rc}\nstdout: ${out}\nstderr: ${err}")
endif()
string(REGEX MATCHALL "\n" newlines "${err}")
list(LENGTH newlines n_lines)
if(NOT n_lines EQUAL 1 OR NOT err MATCHES "^asee_handeye: ")
  message(FATAL_ERROR "${CASE}: expected one stderr line 'asee_handeye: ...', got:\n${err}")
endif()
if(DEFINED EXPECT_STDERR AND NOT err MATCHES "${EXPECT_STDERR}")
  message(FATAL_ERROR "${CASE}: stderr does not match '${EXPECT_STDERR}':\n${err}")
endif()
message(STATUS "${CASE}: exit 1, ${err}")
