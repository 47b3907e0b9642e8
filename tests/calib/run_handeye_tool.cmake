# SPDX-License-Identifier: MIT
# ctest driver for asee_handeye: cmake -DTOOL=... -DFIXTURES=... -DWORK_DIR=... -DCASE=<name>
#   [-DEXPECT_STDERR=<regex>] -P run_handeye_tool.cmake
# CASE good: exit 0 and the JSON recovers the known X (checked by asee_handeye_fixtures check).
# CASE help: --help exits 0 and prints the usage.
# Any other CASE: running on WORK_DIR/CASE.txt exits 1 with exactly one stderr line
# "asee_handeye: ..." matching EXPECT_STDERR.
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
  if(NOT rc EQUAL 0 OR NOT out MATCHES "^usage: asee_handeye FILE")
    message(FATAL_ERROR "--help: exit ${rc}, stdout:\n${out}")
  endif()
  return()
endif()

execute_process(COMMAND "${TOOL}" "${dir}/${CASE}.txt" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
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
