# SPDX-License-Identifier: MIT
find_package(GTest REQUIRED)
include(GoogleTest)

# The sanitizer pass runs the library's own unit, law and oracle tests only: the end-to-end
# runs (app, tools, faults, ROS, packaging, fuzzing, robot SDK) exercise the same library code
# for minutes and are left to the normal build. Set by the asan preset.
option(ASEE_LIBRARY_TESTS_ONLY "Register only the library's unit, law and oracle tests" OFF)

option(ASEE_UNITY_TESTS "Compile each test binary's sources as one translation unit" ON)

# asee_add_test(<name> SOURCES <files...> [PCL] [HEADER_ONLY] [LIBS <libs...>] [PREFIX <prefix>])
# A few focused binaries; each TEST becomes one ctest entry (named <PREFIX><Suite>.<Test>).
# HEADER_ONLY: without asee::instances, so that the binary compiles every body it runs itself.
function(asee_add_test name)
  cmake_parse_arguments(ARG "PCL;HEADER_ONLY" "PREFIX" "SOURCES;LIBS" ${ARGN})
  if(ARG_PCL AND NOT PCL_FOUND)
    message(STATUS "asee: ${name} needs PCL; skipped")
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  # One translation unit per binary: the header-only stages (the normal estimator's eigen
  # solvers, the SIMD kernels, PCL's templates) are then instantiated once per binary rather
  # than once per test file, which is most of the build's time.
  # File-local helpers therefore live in a namespace of their file's own (tests/io).
  if(ASEE_UNITY_TESTS)
    set_target_properties(${name} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
  endif()
  if(ARG_HEADER_ONLY)
    set(_flags asee_own_flags)
  else()
    set(_flags asee_project_flags)
  endif()
  target_link_libraries(${name} PRIVATE asee::asee ${_flags} GTest::gtest GTest::gtest_main ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ASEE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ARG_PCL)
    target_include_directories(${name} SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(${name} PRIVATE ${PCL_LIBRARIES})
  endif()
  set(_prefix_args)
  if(ARG_PREFIX)
    set(_prefix_args TEST_PREFIX "${ARG_PREFIX}")
  endif()
  gtest_discover_tests(${name} ${_prefix_args} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60)
endfunction()

asee_add_test(asee_core_test SOURCES core/traits_test.cpp core/settings_test.cpp)
set(_asee_control_sources control/laws_test.cpp control/kinematics_test.cpp control/shaper_test.cpp
  control/controller_test.cpp control/no_malloc_test.cpp control/joint_guard_test.cpp control/force_tare_test.cpp
  control/workflow_test.cpp control/session_test.cpp control/force_rate_test.cpp)
# Eigen's allocation check must be live in these binaries: EIGEN_RUNTIME_NO_MALLOC on every TU
# (one definition of Eigen's inline code) and NDEBUG removed so eigen_assert fires; header-only,
# so that the session's tick and the joint guard are compiled here, under these definitions,
# not taken from asee::instances.
# The plain build runs them as control.*; the sanitizer build (CI's second pass) runs the same
# tests as control_rt.*, the real-time hygiene variant: every Eigen matrix initialised to NaN,
# so a fixed-size matrix the control code reads before writing shows up as NaN and fails the
# laws. One compile of the control tests per build.
if(NOT ASEE_ENABLE_SANITIZERS)
  asee_add_test(asee_control_test HEADER_ONLY PREFIX "control." SOURCES ${_asee_control_sources})
  target_compile_definitions(asee_control_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(asee_control_test PRIVATE -UNDEBUG)
else()
  asee_add_test(asee_control_rt_test HEADER_ONLY PREFIX "control_rt." SOURCES ${_asee_control_sources})
  target_compile_definitions(asee_control_rt_test PRIVATE EIGEN_RUNTIME_NO_MALLOC EIGEN_INITIALIZE_MATRICES_BY_NAN)
  target_compile_options(asee_control_rt_test PRIVATE -UNDEBUG)
endif()

# ---- calibration and metrics ----------------------------------------------------------------
asee_add_test(asee_calib_test SOURCES calib/hand_eye_test.cpp metrics/metrics_test.cpp)

# Oracle: cv::calibrateHandEye(CALIB_HAND_EYE_PARK). OpenCV is a test-only dependency. Not in the
# sanitizer pass: the hand-eye code it checks runs there in asee_calib_test.
if(NOT ASEE_LIBRARY_TESTS_ONLY)
  find_package(OpenCV QUIET COMPONENTS core calib3d)
  if(OpenCV_FOUND)
    message(STATUS "asee: OpenCV ${OpenCV_VERSION} found; building asee_calib_opencv_test")
    asee_add_test(asee_calib_opencv_test SOURCES calib/hand_eye_opencv_test.cpp LIBS ${OpenCV_LIBS})
    target_include_directories(asee_calib_opencv_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  else()
    message(STATUS "asee: OpenCV (core, calib3d) not found; asee_calib_opencv_test skipped")
  endif()
endif()

# The asee_handeye tool (examples/): a good generated file recovers X; bad files exit 1 with one
# "asee_handeye: ..." line. Fixtures come from tests/calib/hand_eye_fixture.hpp, not by hand.
if(ASEE_BUILD_EXAMPLES)
  add_executable(asee_handeye_fixtures calib/handeye_fixtures.cpp)
  target_link_libraries(asee_handeye_fixtures PRIVATE asee::asee asee_project_flags nlohmann_json::nlohmann_json)
  target_include_directories(asee_handeye_fixtures PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  set(_asee_handeye_cases
    "good|"
    "help|"
    "missing|cannot open '.*missing.txt'"
    "no_file|FILE is required \\(see --help\\)"
    "two_files|unexpected argument '.*two_files.txt' \\(see --help\\)"
    "bad_option|unknown option '--bogus' \\(see --help\\)"
    "non_numeric|non-numeric token '1.0abc' \\(line 4\\)"
    "wrong_count|expected 32 numbers, got 31 \\(line 6\\)"
    "nonrigid_rotation|base_T_flange: R not orthonormal within 1e-06 \\(line 6\\)"
    "nonrigid_last_row|cam_T_target: last row not 0 0 0 1 \\(line 4\\)"
    "two_pairs|fewer than 3 pose pairs \\(2 read\\)"
    "parallel_axes|degenerate: motion rotation axes span fewer than 2 dimensions")
  foreach(_case IN LISTS _asee_handeye_cases)
    string(FIND "${_case}" "|" _bar)
    string(SUBSTRING "${_case}" 0 ${_bar} _name)
    math(EXPR _rest "${_bar} + 1")
    string(SUBSTRING "${_case}" ${_rest} -1 _regex)
    add_test(NAME asee_handeye.${_name}
      COMMAND ${CMAKE_COMMAND}
        -DTOOL=$<TARGET_FILE:asee_handeye> -DFIXTURES=$<TARGET_FILE:asee_handeye_fixtures>
        -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/handeye_tool -DCASE=${_name} "-DEXPECT_STDERR=${_regex}"
        -P ${CMAKE_CURRENT_SOURCE_DIR}/calib/run_handeye_tool.cmake)
  endforeach()
endif()

# Packaging as a consumer sees it: install to a temporary prefix, then build and run
# tests/consumer with find_package(asee CONFIG REQUIRED): asee::asee, asee::parallel, asee::io,
# asee::instances (Pipeline<> with the precompiled pieces), and
# with PCL asee::pcl (every stage one by one on PCL clouds with holes = the pipeline); then again
# without nlohmann_json (asee::asee still there, COMPONENTS io refused).
if(NOT ASEE_LIBRARY_TESTS_ONLY)
add_test(NAME package.find_package_consumer
  COMMAND ${CMAKE_COMMAND}
    -DASEE_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DASEE_CONSUMER_SOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DASEE_WORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_test
    -DASEE_CXX_COMPILER=${CMAKE_CXX_COMPILER} -DASEE_CONSUMER_PCL=${PCL_FOUND}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(package.find_package_consumer PROPERTIES TIMEOUT 600 COST 200)
add_test(NAME package.readme_snippet
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
    -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer/readme_session.cpp
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/check_readme_snippet.cmake)
endif()

asee_add_test(asee_perception_test SOURCES perception/stages_test.cpp perception/filters_test.cpp
                                           perception/normals_test.cpp perception/parallel_test.cpp
                                           perception/contract_test.cpp perception/contact_rim_test.cpp
                                   LIBS asee::parallel)
target_link_libraries(asee_perception_test PRIVATE asee_sim)
# The stage contract's compile-time messages: a slot filled wrongly names the slot and the member.
add_test(NAME perception.contract_messages
  COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/perception/contract/slot_cases.cpp
          "-DINCLUDES=${PROJECT_SOURCE_DIR}/include;$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/perception/contract/run_slot_cases.cmake)
set_tests_properties(perception.contract_messages PROPERTIES COST 60)

# The vectorised kernels against plain oracles (the stages, and each detail/ kernel against its
# plain reference), three times: as built (AVX-512/AVX2/SSE2 on x86-64, whichever the CPU runs),
# without the AVX-512 kernels (the AVX2 ones, on a CPU that has both) and with ASEE_NO_SIMD (the
# plain paths of every other target).
set(ASEE_SIMD_TEST_SOURCES perception/simd_paths_test.cpp perception/simd_kernels_test.cpp)
asee_add_test(asee_simd_test PREFIX "simd." SOURCES ${ASEE_SIMD_TEST_SOURCES})
if(NOT ASEE_LIBRARY_TESTS_ONLY)
  asee_add_test(asee_simd_avx2_test PREFIX "simd_avx2." SOURCES ${ASEE_SIMD_TEST_SOURCES})
  target_compile_definitions(asee_simd_avx2_test PRIVATE ASEE_NO_AVX512_DISPATCH)
endif()
asee_add_test(asee_simd_plain_test PREFIX "simd_plain." SOURCES ${ASEE_SIMD_TEST_SOURCES})
target_compile_definitions(asee_simd_plain_test PRIVATE ASEE_NO_SIMD)

# Counting global operator new: its own binary, so no other test's allocations interfere. Not in
# the sanitizer pass: it counts allocations, and the frames it runs (one- and two-thread) are run
# under the sanitizers by the perception and parallel tests.
if(NOT ASEE_LIBRARY_TESTS_ONLY)
  asee_add_test(asee_alloc_test PREFIX "alloc." SOURCES perception/alloc_test.cpp LIBS asee::parallel)
  target_link_libraries(asee_alloc_test PRIVATE asee_sim)
endif()

# pcl/real_data_test.cpp reads the recorded captures through asee::io.
set(_asee_pcl_sources pcl/oracle_test.cpp pcl/adapter_test.cpp pcl/benchmark_scene_test.cpp)
set(_asee_pcl_libs)
if(TARGET asee::io)
  list(APPEND _asee_pcl_sources pcl/real_data_test.cpp)
  set(_asee_pcl_libs asee::io)
endif()
asee_add_test(asee_pcl_oracle_test PCL SOURCES ${_asee_pcl_sources} LIBS ${_asee_pcl_libs})
if(TARGET asee_pcl_oracle_test)
  target_link_libraries(asee_pcl_oracle_test PRIVATE asee_sim)
  target_include_directories(asee_pcl_oracle_test PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
endif()

# The benchmark's Open3D chain against its PCL chain on the benchmark scene (BenchmarkScenes.*, one
# test, ~2 s): its own small binary, so the Open3D headers and library stay out of every other
# test. Not in the sanitizer pass (a third-party library's chain, not the library's code).
if(ASEE_OPEN3D AND NOT ASEE_LIBRARY_TESTS_ONLY)
  asee_add_test(asee_open3d_chain_test PCL SOURCES pcl/open3d_chain_test.cpp LIBS Open3D::Open3D ${OpenMP_CXX_LIBRARIES})
  target_link_libraries(asee_open3d_chain_test PRIVATE asee_sim)
  target_include_directories(asee_open3d_chain_test PRIVATE ${PROJECT_SOURCE_DIR}/benchmarks)
endif()

if(TARGET asee::io)
asee_add_test(asee_io_test SOURCES io/npy_test.cpp io/pcd_test.cpp io/ply_test.cpp io/rig_json_test.cpp
                                   io/cloud_file_test.cpp io/robustness_test.cpp io/real_data_test.cpp
                           LIBS asee::io)
# Oracle tests against PCL's own PCD reader/writer when PCL and its io library are installed.
# (The top-level find_package(PCL) does not ask for the io component; link it directly.)
if(PCL_FOUND)
  find_library(ASEE_PCL_IO_LIBRARY NAMES pcl_io)
endif()
if(PCL_FOUND AND ASEE_PCL_IO_LIBRARY)
  target_sources(asee_io_test PRIVATE io/pcd_pcl_oracle_test.cpp)
  target_include_directories(asee_io_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
  target_link_libraries(asee_io_test PRIVATE ${ASEE_PCL_IO_LIBRARY} ${PCL_LIBRARIES})
  # asee::io against pcl::io on the fuzz seeds, the real files and hostile files, each read in a
  # forked child (docs/io.md: why the tools keep asee::io). Not in the sanitizer pass: it measures
  # PCL, and its children cap their address space, which ASan's shadow memory does not fit.
  # In asee_io_test's unity TU, which parses PCL's headers already.
  if(NOT ASEE_ENABLE_SANITIZERS)
    target_sources(asee_io_test PRIVATE io/pcl_readers_test.cpp)
  endif()
else()
  message(STATUS "asee: PCL io not found; asee_io_test runs without the PCL oracle tests")
endif()
else()
  message(STATUS "asee: no asee::io (nlohmann_json missing); asee_io_test skipped")
endif()

# ---- tools as users run them (asee_normal) -----------------------------------------------------
if(ASEE_BUILD_EXAMPLES)
  asee_add_test(asee_tools_test PREFIX "tools." SOURCES tools/asee_normal_test.cpp LIBS asee::io)
  target_link_libraries(asee_tools_test PRIVATE asee_sim)
  target_compile_definitions(asee_tools_test PRIVATE ASEE_NORMAL_BIN="$<TARGET_FILE:asee_normal>")
  add_dependencies(asee_tools_test asee_normal)
  # A pipeline with stages of the user's own (examples/asee_custom_stage.cpp): their flags.
  add_test(NAME tools.custom_stage
           COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:asee_custom_stage> -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/run_custom_stage.cmake)
endif()

# ---- the reference app on its default scenes: its goals, against the test's own list ------------
if(ASEE_BUILD_EXAMPLES)
  add_test(NAME app.reference_app_goals
    COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:asee_reference_app> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/app_results
            -P ${CMAKE_CURRENT_SOURCE_DIR}/app/run_reference_app.cmake)
  set_tests_properties(app.reference_app_goals PROPERTIES TIMEOUT 1500 LABELS app COST 350)
  # The goals check itself, on the committed results with one defect at a time (python3 runs the
  # stand-in app).
  find_program(ASEE_PYTHON3 python3)
  if(ASEE_PYTHON3)
    add_test(NAME app.reference_app_goals_check
      COMMAND ${CMAKE_COMMAND} -DRESULTS=${PROJECT_SOURCE_DIR}/examples/results -DOUT=${CMAKE_CURRENT_BINARY_DIR}/goals_check
              -P ${CMAKE_CURRENT_SOURCE_DIR}/app/run_goals_check.cmake)
  endif()
  add_test(NAME app.reference_app_cli
    COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:asee_reference_app> -P ${CMAKE_CURRENT_SOURCE_DIR}/app/run_reference_app_cli.cmake)
endif()

# ---- libFuzzer targets: tests/fuzz/run_fuzzers.sh builds them with clang-14 in
# <build>/fuzz (a separate clang build dir) and runs each for ASEE_FUZZ_SECONDS on a copy of its
# seed corpus. Not registered in sanitizer builds (the fuzzers carry ASan + UBSan themselves),
# nor with ASEE_LIBRARY_TESTS_ONLY (a clang build of its own and minutes of fuzzing).
find_program(ASEE_FUZZ_CXX NAMES clang++-14)
set(ASEE_FUZZ_SECONDS 10 CACHE STRING "fuzz.all: fuzzing time per target [s]")
if(ASEE_FUZZ_CXX AND NOT ASEE_ENABLE_SANITIZERS AND NOT ASEE_LIBRARY_TESTS_ONLY)
  add_test(NAME fuzz.all
    COMMAND ${CMAKE_COMMAND} -E env ASEE_FUZZ_BUILD_DIR=${PROJECT_BINARY_DIR}/fuzz CXX_FUZZ=${ASEE_FUZZ_CXX}
            ASEE_FUZZ_SECONDS=${ASEE_FUZZ_SECONDS} ASEE_FUZZ_JOBS=2
            bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzers.sh)
  # COST: the longest tests start first on a clean clone (no timing history yet) [s, rough].
  set_tests_properties(fuzz.all PROPERTIES LABELS fuzz TIMEOUT 900 COST 600)
elseif(NOT ASEE_FUZZ_CXX)
  message(STATUS "asee: clang++-14 not found; fuzz.all skipped")
endif()

# ---- fault injection on the simulated rig -----------------------------------------------------
find_package(Threads REQUIRED)
if(NOT ASEE_LIBRARY_TESTS_ONLY)
asee_add_test(asee_fault_test PREFIX "faults." SOURCES faults/fault_scenarios_test.cpp LIBS Threads::Threads)
target_link_libraries(asee_fault_test PRIVATE asee_sim)
# Soak: 120 simulated seconds of a teleoperated scan with random faults; the JSON is checked.
if(ASEE_BUILD_EXAMPLES)
  add_test(NAME faults.soak_short
    COMMAND ${CMAKE_COMMAND} -DAPP=$<TARGET_FILE:asee_reference_app> -DSECONDS=120
      -DJSON=${CMAKE_CURRENT_BINARY_DIR}/soak_short.json -DFORCE_CAP=10
      -P ${CMAKE_CURRENT_SOURCE_DIR}/faults/run_soak.cmake)
  set_tests_properties(faults.soak_short PROPERTIES TIMEOUT 300 COST 30)
endif()

# ---- robot-limit sweep (tests/safety): the control stack on a test-side Franka ------------------
# The arm is an Orocos KDL chain; libfranka's own limitRate is the oracle for the Cartesian and
# joint commands, compiled from the vendored sources in ASEE_VENDOR_DIR (never copied into the
# project): 0.9.2 (Panda) from its tarball, 0.21.2 (FR3) from its folder. Both define the same
# franka::limitRate symbols, so each robot has its own binary.
# End-to-end, so not in the sanitizer pass (ASEE_LIBRARY_TESTS_ONLY): the control code it drives
# runs there in control_rt.*.
if(DEFINED ENV{ASEE_VENDOR_DIR})
  set(ASEE_VENDOR_DIR "$ENV{ASEE_VENDOR_DIR}" CACHE PATH "Third-party SDK sources read by the tests" FORCE)
else()
  set(ASEE_VENDOR_DIR "${PROJECT_SOURCE_DIR}/../shared/vendor" CACHE PATH "Third-party SDK sources read by the tests")
endif()
find_package(orocos_kdl QUIET)
set(_asee_franka_092_tar "${ASEE_VENDOR_DIR}/libfranka-0.9.2.tar.gz")
set(_asee_franka_0212_dir "${ASEE_VENDOR_DIR}/libfranka-0.21.2-rate-limiting")
set(ASEE_SAFETY_TARGETS)
if(NOT orocos_kdl_FOUND)
  message(STATUS "asee: Orocos KDL (liborocos-kdl-dev) not found; safety sweep skipped")
else()
  # The arms' FK and Jacobian against KDL on their makers' descriptions; libfranka's fr3.urdf
  # through urdfdom when both are at hand.
  asee_add_test(asee_kinematics_kdl_test PREFIX "kinematics_kdl." SOURCES control/kinematics_kdl_test.cpp
                LIBS ${orocos_kdl_LIBRARIES})
  target_include_directories(asee_kinematics_kdl_test SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  find_package(urdfdom QUIET)
  if(urdfdom_FOUND)
    target_link_libraries(asee_kinematics_kdl_test PRIVATE ${urdfdom_LIBRARIES})
    target_include_directories(asee_kinematics_kdl_test SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})
    target_compile_definitions(asee_kinematics_kdl_test PRIVATE ASEE_HAVE_URDFDOM)
  else()
    message(STATUS "asee: urdfdom (liburdfdom-dev) not found; the FR3's URDF check skipped")
  endif()
  if(EXISTS "${_asee_franka_0212_dir}/fr3.urdf")
    target_compile_definitions(asee_kinematics_kdl_test PRIVATE ASEE_FR3_URDF="${_asee_franka_0212_dir}/fr3.urdf")
  endif()
  # The sweep and the arm-model tests are compiled once; each robot's binary adds its release's
  # oracle and rate_limiting.cpp, and the tests pick the robot from the linked release.
  add_library(asee_safety_common OBJECT safety/sweep.cpp safety/arm_model_test.cpp safety/session_sweep.cpp)
  find_package(CLI11 2.1 CONFIG REQUIRED)
  target_link_libraries(asee_safety_common PRIVATE asee::asee asee_sim asee_project_flags GTest::gtest CLI11::CLI11)
  target_include_directories(asee_safety_common PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_include_directories(asee_safety_common SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
  # asee_add_safety(<robot> <oracle source> PATHS <cartesian|joint>... [RATE_LIMITING <rate_limiting.cpp> <include dir>])
  # "workflow" -> "Workflow": the GoogleTest name of a ctest's part.
  function(_asee_capitalized out word)
    string(SUBSTRING ${word} 0 1 _head)
    string(TOUPPER ${_head} _head)
    string(SUBSTRING ${word} 1 -1 _tail)
    set(${out} "${_head}${_tail}" PARENT_SCOPE)
  endfunction()

  function(asee_add_safety robot oracle)
    cmake_parse_arguments(ARG "" "" "PATHS;RATE_LIMITING" ${ARGN})
    set(name asee_safety_${robot})
    list(LENGTH ARG_RATE_LIMITING _rl)
    set(_rl_source)
    if(_rl EQUAL 2)
      list(GET ARG_RATE_LIMITING 0 _rl_source)
      list(GET ARG_RATE_LIMITING 1 _rl_include)
    endif()
    add_executable(${name} $<TARGET_OBJECTS:asee_safety_common> safety/${oracle} ${_rl_source})
    target_link_libraries(${name} PRIVATE asee::asee asee_project_flags GTest::gtest ${orocos_kdl_LIBRARIES})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_include_directories(${name} SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS})
    if(_rl_source)
      target_include_directories(${name} SYSTEM PRIVATE ${_rl_include})
      # libfranka's source as released: its warnings are not ours.
      set_source_files_properties(${_rl_source} TARGET_DIRECTORY ${name} PROPERTIES COMPILE_OPTIONS "-w")
    endif()
    add_test(NAME safety.${robot}_arm_model COMMAND ${name} --gtest_filter=ArmModel.*)
    foreach(_path ${ARG_PATHS})
      _asee_capitalized(_P ${_path})
      add_test(NAME safety.sweep_${robot}_${_path} COMMAND ${name} --gtest_filter=Sweep.${_P})
      set_tests_properties(safety.sweep_${robot}_${_path} PROPERTIES TIMEOUT 600 LABELS safety)
      # The whole workflow and each fault; both ends of every setting validate accepts: the
      # stream's shares, the controller's gains; every setting at once, drawn (random_settings:
      # in this build only, not again under the sanitizers or g++-11, for CI's time).
      foreach(_what workflow faults share_ends gain_ends random_settings)
        string(REPLACE "_ends" "" _e ${_what})
        _asee_capitalized(_W ${_e})
        if(_what MATCHES "_ends$")
          set(_W "${_W}Ends")
        elseif(_what STREQUAL "random_settings")
          set(_W "RandomSettings")
        endif()
        add_test(NAME safety.session_${robot}_${_what}_${_path} COMMAND ${name} --gtest_filter=Session.${_W}${_P})
        set_tests_properties(safety.session_${robot}_${_what}_${_path} PROPERTIES TIMEOUT 600 LABELS safety)
      endforeach()
    endforeach()
    set(ASEE_SAFETY_TARGETS ${ASEE_SAFETY_TARGETS} ${name} PARENT_SCOPE)
  endfunction()

  if(EXISTS "${_asee_franka_092_tar}")
    # Only the three files limitRate needs, into the build folder.
    set(_asee_franka_092 "${CMAKE_CURRENT_BINARY_DIR}/vendor/libfranka-0.9.2")
    file(ARCHIVE_EXTRACT INPUT "${_asee_franka_092_tar}" DESTINATION "${CMAKE_CURRENT_BINARY_DIR}/vendor"
         PATTERNS libfranka-0.9.2/src/rate_limiting.cpp libfranka-0.9.2/include/franka/rate_limiting.h
                  libfranka-0.9.2/include/franka/control_tools.h)
    asee_add_safety(panda franka_oracle_0_9_2.cpp PATHS cartesian joint
                    RATE_LIMITING "${_asee_franka_092}/src/rate_limiting.cpp" "${_asee_franka_092}/include")
  else()
    message(STATUS "asee: ${_asee_franka_092_tar} not found; Panda safety sweep skipped")
  endif()
  if(EXISTS "${_asee_franka_0212_dir}/src/rate_limiting.cpp")
    asee_add_safety(fr3 franka_oracle_0_21_2.cpp PATHS cartesian joint
                    RATE_LIMITING "${_asee_franka_0212_dir}/src/rate_limiting.cpp" "${_asee_franka_0212_dir}/include")
  else()
    message(STATUS "asee: ${_asee_franka_0212_dir} not found; FR3 safety sweep skipped")
  endif()
  # The KUKA LBR iiwa 14: no libfranka, its own limits; FRI streams joint positions, so the joint
  # path only (the shaper's joint velocity, integrated).
  asee_add_safety(iiwa14 arm_oracle_iiwa14.cpp PATHS joint)

  # docs/safety_table.md from one run of each binary (cmake --build build --target safety_table).
  if(ASEE_SAFETY_TARGETS)
    set(_asee_safety_bins)
    foreach(_t IN LISTS ASEE_SAFETY_TARGETS)
      list(APPEND _asee_safety_bins "$<TARGET_FILE:${_t}>")
    endforeach()
    string(JOIN "|" _asee_safety_bins ${_asee_safety_bins})  # one argument through VERBATIM
    add_custom_target(safety_table
      COMMAND ${CMAKE_COMMAND} "-DBINARIES=${_asee_safety_bins}" -DOUT=${PROJECT_SOURCE_DIR}/docs/safety_table.md
              -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/safety_table -DREADME=${PROJECT_SOURCE_DIR}/docs/safety.md
              -P ${CMAKE_CURRENT_SOURCE_DIR}/safety/write_table.cmake
      DEPENDS ${ASEE_SAFETY_TARGETS}
      COMMENT "Sweeping both robots and both command paths into docs/safety_table.md"
      VERBATIM)
  endif()
endif()
endif()

# ---- the D405-faithful simulated rig (examples/sim): noise, near limit, skin, calibration ------
if(NOT ASEE_LIBRARY_TESTS_ONLY)
  asee_add_test(asee_sim_test PREFIX "sim." SOURCES sim/sim_test.cpp sim/tip_normal_d405_test.cpp sim/skin_family_test.cpp LIBS Threads::Threads)
  target_link_libraries(asee_sim_test PRIVATE asee_sim)
  # docs/perception.md's skin-family table and figures from one run of the family test.
  if(EXISTS /usr/bin/python3)
    set(_asee_doc_python /usr/bin/python3)  # Debian's python3-matplotlib belongs to it
  else()
    set(_asee_doc_python python3)
  endif()
  add_custom_target(skin_family_doc
    COMMAND ${CMAKE_COMMAND} -E env ASEE_FAMILY_CSV=${CMAKE_CURRENT_BINARY_DIR}/skin_family.csv
            $<TARGET_FILE:asee_sim_test> --gtest_filter=SkinFamily.*
    COMMAND ${_asee_doc_python} ${CMAKE_CURRENT_SOURCE_DIR}/sim/skin_family_doc.py
            ${CMAKE_CURRENT_BINARY_DIR}/skin_family.csv ${PROJECT_SOURCE_DIR}/docs/perception.md ${PROJECT_SOURCE_DIR}/docs
    DEPENDS asee_sim_test
    COMMENT "The tip estimator over the skin family into docs/perception.md"
    VERBATIM)
endif()
