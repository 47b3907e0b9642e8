# SPDX-License-Identifier: MIT
# run_reference_app.cmake against fake_reference_app.py (-DRESULTS=<examples/results> -DOUT=<dir>),
# in seconds and without the app: the committed results pass, and each defect fails with its
# message.
set(cases
  "|"
  "missing|goal torso_indented_max_deg missing from summary.json"
  "off|a2_error_deg = 2.5, goal <= 2.0"
  "figure|a3.chamfer_mm = 1.2, goal"
  "limit|the app judges a1_response_s against 2.0, this test against 1.0"
  "extra|summary.json has goal new_goal, which this test does not list"
  "null|a1_residual_deg not measured"
  "force|force.error_n_mean = -0.07")
foreach(c IN LISTS cases)
  string(FIND "${c}" "|" bar)
  string(SUBSTRING "${c}" 0 ${bar} mode)
  math(EXPR from "${bar} + 1")
  string(SUBSTRING "${c}" ${from} -1 want)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env MODE=${mode} RESULTS=${RESULTS} ${CMAKE_COMMAND}
                          -DAPP=${CMAKE_CURRENT_LIST_DIR}/fake_reference_app.py -DOUT=${OUT}
                          -P ${CMAKE_CURRENT_LIST_DIR}/run_reference_app.cmake
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  string(REGEX REPLACE "[ \n]+" " " out "${out}")  # CMake wraps its error messages
  if(mode STREQUAL "")
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "the committed results fail the goals:\n${out}")
    endif()
    message(STATUS "ok: the committed results meet the goals")
  else()
    string(FIND "${out}" "${want}" at)
    if(rc EQUAL 0 OR at EQUAL -1)
      message(FATAL_ERROR "MODE=${mode}: expected a failure with '${want}', got rc ${rc}:\n${out}")
    endif()
    message(STATUS "ok: ${mode}: ${want}")
  endif()
endforeach()
