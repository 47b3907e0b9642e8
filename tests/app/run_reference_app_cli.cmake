# SPDX-License-Identifier: MIT
# asee_reference_app's command line: --help exits 0 and lists every option; a bad value or an
# unknown option exits 1 with ONE stderr line "asee_reference_app: ..." naming what is wrong,
# before any experiment runs. Inputs: -DAPP=<binary>.
execute_process(COMMAND "${APP}" --help RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT err STREQUAL "")
  message(FATAL_ERROR "--help: exit ${rc}, stderr: ${err}")
endif()
foreach(opt --out --json --width --repeats --phase --scan --estimator --seed --robot --path --soak --ideal --no-figures --quiet
            "panda|fr3" "cartesian|joint" "tip|paper")
  string(FIND "${out}" "${opt}" at)
  if(at LESS 0)
    message(FATAL_ERROR "--help does not list ${opt}:\n${out}")
  endif()
endforeach()

# "<args, space-separated>|<regex the one stderr line must match>"
set(cases
  "--robot ur5|--robot: must be 'panda' or 'fr3', got 'ur5'"
  "--path torque|--path: must be 'cartesian' or 'joint', got 'torque'"
  "--estimator magic|--estimator: must be 'tip' or 'paper', got 'magic'"
  "--width 30|--width: expects an integer in \\[64, 1920\\], got '30'"
  "--phase nan|--phase: expects a number in \\[2, 30\\], got 'nan'"
  "--seed -1|--seed: expects an integer in \\[0, 1000000000\\], got '-1'"
  "--soak 0|--soak: expects a number in \\[1, 1000000\\], got '0'"
  "--bogus|unknown option '--bogus'"
  "--quiet --robot|--robot: 1 required"
  "stray|unexpected argument 'stray'")
foreach(c IN LISTS cases)
  string(FIND "${c}" "|" bar)
  string(SUBSTRING "${c}" 0 ${bar} shown)
  separate_arguments(args UNIX_COMMAND "${shown}")
  math(EXPR rest "${bar} + 1")
  string(SUBSTRING "${c}" ${rest} -1 regex)
  execute_process(COMMAND "${APP}" --no-figures ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  string(REGEX MATCHALL "\n" newlines "${err}")
  list(LENGTH newlines n)
  if(NOT rc EQUAL 1 OR NOT n EQUAL 1 OR NOT err MATCHES "^asee_reference_app: ${regex}" OR NOT out STREQUAL "")
    message(FATAL_ERROR "'${shown}': exit ${rc} (expected 1), stderr (expected one line matching '${regex}'):\n"
                        "${err}stdout:\n${out}")
  endif()
  message(STATUS "'${shown}': ${err}")
endforeach()
