# SPDX-License-Identifier: MIT
# Installs asee from ASEE_BINARY_DIR into a fresh prefix, then configures, builds and runs the
# consumer project against it, exactly as a downstream project would. Built at -O0 (Debug): this
# checks the package, not the optimizer, and the umbrella header's estimator costs minutes at -O3.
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
if(NOT EXISTS "${prefix}/share/cmake/asee/aseeInstancesTargets.cmake")
  message(FATAL_ERROR "consumer test: asee::instances was not installed")
endif()
# asee::io is installed when asee was built with nlohmann_json.
if(EXISTS "${prefix}/share/cmake/asee/aseeIoTargets.cmake")
  set(expect_io ON)
else()
  set(expect_io OFF)
endif()
run_step("configure" ${CMAKE_COMMAND} -S "${ASEE_CONSUMER_SOURCE}" -B "${build}"
  -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${ASEE_CXX_COMPILER} -DCMAKE_BUILD_TYPE=Debug
  -DASEE_CONSUMER_EXPECT_IO=${expect_io} -DASEE_CONSUMER_PCL=${ASEE_CONSUMER_PCL})
run_step("build" ${CMAKE_COMMAND} --build "${build}" --parallel 2)
run_step("run" "${build}/consumer_app")
run_step("run the README's session snippet" "${build}/consumer_readme_session")
run_step("run parallel" "${build}/consumer_parallel")
run_step("run Pipeline<> with asee::instances" "${build}/consumer_pipeline")
if(ASEE_CONSUMER_PCL)
  run_step("run pcl stages" "${build}/consumer_pcl_stages")
endif()
if(expect_io)
  run_step("run io" "${build}/consumer_io")
  # A consumer without nlohmann_json still gets asee::asee and asee::parallel, and no asee::io
  # (the consumer's CMakeLists checks both at configure time). Its sources are the ones built
  # above, and main.cpp fails to compile if the umbrella header pulls in nlohmann_json, so
  # configuring is the check; building them again would test nothing new.
  set(build_no_json "${ASEE_WORK_DIR}/build-no-json")
  run_step("configure without nlohmann_json" ${CMAKE_COMMAND} -S "${ASEE_CONSUMER_SOURCE}" -B "${build_no_json}"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_CXX_COMPILER=${ASEE_CXX_COMPILER} -DCMAKE_BUILD_TYPE=Debug
    -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON -DASEE_CONSUMER_EXPECT_IO=OFF)
  # ... and asking for the io component then fails at find_package, naming the dependency.
  file(MAKE_DIRECTORY "${ASEE_WORK_DIR}/needs-io")
  file(WRITE "${ASEE_WORK_DIR}/needs-io/CMakeLists.txt"
    "cmake_minimum_required(VERSION 3.16)\nproject(needs_io LANGUAGES CXX)\n"
    "find_package(asee CONFIG REQUIRED COMPONENTS io)\n")
  execute_process(COMMAND ${CMAKE_COMMAND} -S "${ASEE_WORK_DIR}/needs-io" -B "${ASEE_WORK_DIR}/needs-io/build"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0 OR NOT "${out}${err}" MATCHES "nlohmann_json")
    message(FATAL_ERROR "consumer test: COMPONENTS io without nlohmann_json: exit ${rc}, expected a failure "
                        "naming nlohmann_json:\n${out}${err}")
  endif()
endif()
