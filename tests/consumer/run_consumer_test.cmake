# SPDX-License-Identifier: MIT
# Installs asee from ASEE_BINARY_DIR into a fresh prefix, then configures, builds and runs the
# consumer project against it, exactly as a downstream project would.
file(REMOVE_RECURSE "${ASEE_WORK_DIR}")
set(prefix "${ASEE_WORK_DIR}/prefix")
set(build "${ASEE_WORK_DIR}/build")

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer test: ${what} failed (${rc}):\n${err}")
  endif()
endfunction()

run_step("install" ${CMAKE_COMMAND} --install "${ASEE_BINARY_DIR}" --prefix "${prefix}")
if(NOT EXISTS "${prefix}/share/cmake/asee/aseeConfig.cmake")
  message(FATAL_ERROR "consumer test: aseeConfig.cmake was not installed")
endif()
run_step("configure" ${CMAKE_COMMAND} -S "${ASEE_CONSUMER_SOURCE}" -B "${build}"
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${ASEE_CXX_COMPILER} -DCMAKE_BUILD_TYPE=Release)
run_step("build" ${CMAKE_COMMAND} --build "${build}")
run_step("run" "${build}/consumer_app")
run_step("run parallel" "${build}/consumer_parallel")
