# SPDX-License-Identifier: MIT
# The stage contract's messages (include/asee/pipeline/stage_contract.hpp): compiles
# slot_cases.cpp (-DCXX=<compiler> -DINCLUDES=<dir;dir> -DSRC=<slot_cases.cpp>) alone, which must
# compile, then with -DASEE_BAD_CASES, which must fail with every case's static_assert naming
# its slot and member.
set(expected
  "slot Sampler \\(member downsample\\) needs StageResult apply"
  "slot Exclude \\(member probe_exclusion\\) needs StageResult apply"
  "slot Voxel \\(member voxel_grid\\) needs StageResult apply"
  "slot Outlier \\(member outlier_removal\\) needs StageResult apply"
  "slot Estimator \\(member estimator\\) needs NormalEstimate apply"
  "slot Crop \\(member crop\\) needs StageResult apply"
  "slot Fuse \\(member fusion\\) needs StageResult apply"
  "visit_settings must be static and take a const stage too"
  "slot Estimator \\(member estimator\\): precrop_half_extent must be"
  "check_settings must be std::string check_settings\\(\\) const"
  "slot Estimator \\(member estimator\\) has no Eigen::Vector2f precrop_half_extent")
# -DASEE_USE_INSTANCES: the surface fits and the joint guard only declared, as for a consumer of
# asee::instances; the contract is in the pipeline's templates, and a syntax check links nothing.
set(flags -std=c++17 -fsyntax-only -DASEE_USE_INSTANCES)
foreach(dir IN LISTS INCLUDES)
  list(APPEND flags -isystem ${dir})
endforeach()

execute_process(COMMAND "${CXX}" ${flags} "${SRC}" RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the well-formed pipeline does not compile:\n${out}")
endif()
message(STATUS "ok: a pipeline of well-formed stages compiles")

execute_process(COMMAND "${CXX}" ${flags} -DASEE_BAD_CASES "${SRC}" RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE out)
if(rc EQUAL 0)
  message(FATAL_ERROR "the ill-formed pipelines compile")
endif()
set(n 0)
foreach(message IN LISTS expected)
  math(EXPR n "${n} + 1")
  if(NOT out MATCHES "static[ _]assert[^\n]*${message}")
    message(FATAL_ERROR "case ${n} fails without the static_assert '${message}':\n${out}")
  endif()
  message(STATUS "ok: case ${n}: ${message}")
endforeach()
# Case 8 twice: a non-static visit_settings, and a static one that cannot take a const stage.
string(REGEX MATCHALL "static[ _]assert[^\n]*visit_settings must be static" visits "${out}")
list(LENGTH visits n)
if(NOT n EQUAL 2)
  message(FATAL_ERROR "the visit_settings message comes ${n} times, not 2:\n${out}")
endif()
message(STATUS "ok: case 8 for both shapes of visit_settings")
