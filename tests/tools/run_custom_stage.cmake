# SPDX-License-Identifier: MIT
# examples/asee_custom_stage as a user runs it (-DBIN=<asee_custom_stage>): the flags of its own
# stages are offered and reach them, the flags of the stages it replaced are gone, its range is
# checked, the ROI pre-crop asks its estimator, and its normal on the synthetic plane is right.

# Runs BIN with the arguments; sets rc, out, err and the JSON line's fields in the caller.
function(run_tool)
  execute_process(COMMAND "${BIN}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(rc "${rc}" PARENT_SCOPE)
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
  foreach(field status error_deg after_probe_exclusion after_voxel_grid)
    string(REGEX MATCH "\"${field}\": \"?([^,\"}]+)" _m "${out}")
    set(${field} "${CMAKE_MATCH_1}" PARENT_SCOPE)
  endforeach()
endfunction()

# expect(<what> <condition...>): fails, printing the run, unless if(<condition>) holds.
function(expect what)
  if(NOT (${ARGN}))
    message(FATAL_ERROR "asee_custom_stage: ${what}\nrc=${rc}\nstdout:\n${out}\nstderr:\n${err}")
  endif()
  message(STATUS "ok: ${what}")
endfunction()

# --help: the user's stages' flags beside the library's; the replaced stages' flags are gone.
run_tool(--help)
expect("--help exits 0" rc EQUAL 0)
foreach(flag --grid-leaf --plane-radius --plane-min-points --z-min --sor-k --roi-precrop)
  string(FIND "${out}" "${flag} " at)
  expect("--help offers ${flag}" NOT at EQUAL -1)
endforeach()
foreach(flag --leaf --estimator --fit-radius)
  string(FIND "${out}" "${flag} " at)
  expect("--help has no ${flag} (its stage was replaced)" at EQUAL -1)
endforeach()

# The default: a valid normal within 1 deg of the 20 deg plane's.
run_tool()
expect("the default run exits 0" rc EQUAL 0)
expect("the default run's normal is valid" status STREQUAL ok)
set(voxels_5mm ${after_voxel_grid})
set(excluded_full ${after_probe_exclusion})

# --grid-leaf reaches the user's voxel grid: twice the edge, about a quarter of the voxels on a plane.
run_tool(--grid-leaf 0.01)
expect("--grid-leaf 0.01 exits 0" rc EQUAL 0)
math(EXPR voxels_bound "${voxels_5mm} / 2")
expect("--grid-leaf 0.01 gives fewer than half the voxels of 5 mm (${after_voxel_grid} vs ${voxels_5mm})" after_voxel_grid LESS voxels_bound)

# --plane-min-points reaches the user's estimator: more than the points it has is refused.
run_tool(--plane-min-points 100000000)
expect("--plane-min-points above the fitted points exits 2" rc EQUAL 2)
expect("... with too_few_points" status STREQUAL too_few_points)

# The setting's range comes from its description.
run_tool(--grid-leaf 0)
expect("--grid-leaf 0 exits 1" rc EQUAL 1)
string(FIND "${err}" "--grid-leaf" at)
expect("... naming --grid-leaf" NOT at EQUAL -1)

# The ROI pre-crop asks the user's estimator for its region (30 mm + the 50 mm margin).
run_tool(--roi-precrop true)
expect("--roi-precrop true exits 0" rc EQUAL 0)
expect("--roi-precrop true keeps fewer points (${after_probe_exclusion} vs ${excluded_full})" after_probe_exclusion LESS excluded_full)

# A steeper plane, still within 1 deg.
run_tool(--tilt 40)
expect("--tilt 40 exits 0 (error ${error_deg} deg)" rc EQUAL 0)
