# SPDX-License-Identifier: MIT
# Runs asee_reference_app on its default scenes, in the default D405-faithful world and in the
# ideal one (--ideal: white k_z noise, rigid skin, exact calibration), and checks each run's goals
# in its JSON summary against the list below, and that the figures were written. Inputs:
# -DAPP=<binary> -DOUT=<dir>.
#
# The goals, typed here and not read from the app: summary.json's name under "goals", the largest
# value that meets it, and where else summary.json holds the figure the goal judges ("-": only
# under "goals"), whose |figure| must meet the limit too. examples/app/goals.hpp is the app's
# copy and must say the same: a goal missing from summary.json, one this list lacks, another
# limit, or a value or figure off its goal fails.
set(goal_list
  "a1_residual_deg|0.5|a1 residual_deg_mean"          # A1 residual, mean [deg]
  "a1_response_s|1.0|a1 response_s_mean"              # A1 response time, mean [s]
  "a2_error_deg|2.0|a2 error_deg_mean"                # A2, 12 targets, mean [deg]
  "a3_chamfer_mm|1.0|a3 chamfer_mm"                   # A3 Chamfer distance [mm]
  "force_error_mean_abs_n|0.05|force error_n_mean"    # |true force error mean| [N]
  "force_error_std_n|0.15|force error_n_std"          # true force error std [N]
  "forearm_indented_mean_deg|1.5|-"                   # tip, forearm, skin dimpled 2-5 mm, mean [deg]
  "forearm_indented_max_deg|3.0|-"                    # ... max [deg]
  "torso_indented_mean_deg|1.2|-"                     # tip, torso, skin dimpled 2-5 mm, mean [deg]
  "torso_indented_max_deg|2.5|-"                      # ... max [deg]
  "forearm_tip_deg|3.0|estimators forearm_tip_deg_mean")  # tip, forearm 0-1.5 cm off the ridge [deg]
file(REMOVE_RECURSE "${OUT}")
set(failed "")
function(get var)
  string(JSON v GET "${j}" ${ARGN})
  set(${var} "${v}" PARENT_SCOPE)
endfunction()
macro(goal value op limit what)
  if(NOT (${value} ${op} ${limit}))
    string(APPEND failed "${world}: ${what}; ")
  endif()
endmacro()
set(all_verdicts "")
foreach(world default ideal)
set(dir "${OUT}/${world}")
set(flags "")
if(world STREQUAL "ideal")
  set(flags --ideal)
endif()
execute_process(COMMAND "${APP}" ${flags} --out "${dir}" --json "${dir}/summary.json" --quiet
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "asee_reference_app ${flags} exited ${rc}: ${err}")
endif()
file(READ "${dir}/summary.json" j)
# Each goal of the list: present, a number, within this list's limit, judged by the app against
# the same limit, and the figure it judges within the limit too.
set(verdicts "")
set(listed "")
foreach(entry IN LISTS goal_list)
  string(REPLACE "|" ";" entry "${entry}")
  list(GET entry 0 key)
  list(GET entry 1 limit)
  list(GET entry 2 figure)
  list(APPEND listed "${key}")
  string(JSON value ERROR_VARIABLE missing GET "${j}" goals ${key} value)
  if(missing)
    string(APPEND failed "${world}: goal ${key} missing from summary.json; ")
    continue()
  endif()
  string(JSON app_limit ERROR_VARIABLE no_limit GET "${j}" goals ${key} limit)
  string(JSON met ERROR_VARIABLE no_met GET "${j}" goals ${key} met)
  string(APPEND verdicts "${key} ${value} (<= ${limit}); ")
  if(NOT value MATCHES "^-?[0-9]")
    string(APPEND failed "${world}: ${key} not measured (${value}); ")
  elseif(value LESS 0 OR value GREATER limit)
    string(APPEND failed "${world}: ${key} = ${value}, goal <= ${limit}; ")
  endif()
  if(no_limit OR NOT app_limit EQUAL limit)
    string(APPEND failed "${world}: the app judges ${key} against ${app_limit}, this test against ${limit}; ")
  endif()
  if(no_met OR NOT met)
    string(APPEND failed "${world}: the app says ${key} is not met; ")
  endif()
  if(NOT figure STREQUAL "-")
    string(REPLACE " " ";" path "${figure}")
    string(REPLACE " " "." figure "${figure}")
    string(JSON x ERROR_VARIABLE no_figure GET "${j}" ${path})
    if(no_figure OR NOT x MATCHES "^-?[0-9]")
      string(APPEND failed "${world}: ${figure} missing from summary.json; ")
    elseif(x GREATER limit OR x LESS -${limit})
      string(APPEND failed "${world}: ${figure} = ${x}, goal |${figure}| <= ${limit}; ")
    endif()
  endif()
endforeach()
# A goal the app judges that the list does not hold would go unchecked here.
string(JSON n_goals ERROR_VARIABLE no_goals LENGTH "${j}" goals)
if(no_goals)
  set(n_goals 0)
endif()
if(n_goals GREATER 0)
  math(EXPR last "${n_goals} - 1")
  foreach(i RANGE ${last})
    string(JSON key MEMBER "${j}" goals ${i})
    list(FIND listed "${key}" at)
    if(at EQUAL -1)
      string(APPEND failed "${world}: summary.json has goal ${key}, which this test does not list; ")
    endif()
  endforeach()
endif()
get(all_met goals_met)
goal("${all_met}" STREQUAL "ON" "goals_met is ${all_met}")
foreach(fig fig_a1_normal_error.png fig_force_profile.png fig_normal_vs_indentation.png a1_normal_error.csv
            force_profile.csv a2_targets.csv normal_vs_indentation.csv)
  if(NOT EXISTS "${dir}/${fig}")
    string(APPEND failed "${world}: ${fig} not written; ")
  endif()
endforeach()
# The indentation sweep: 13 depths x 2 anatomies x 2 estimators, every error a finite number over
# frames that gave a normal (its 2-5 mm goals are among the app's verdicts above).
if(EXISTS "${dir}/normal_vs_indentation.csv")
  file(STRINGS "${dir}/normal_vs_indentation.csv" rows)
  list(POP_FRONT rows header)
  list(LENGTH rows n_rows)
  goal(${n_rows} EQUAL 52 "normal_vs_indentation.csv has ${n_rows} rows, not 13 x 2 x 2")
  set(number "^[0-9]+(\\.[0-9]+)?(e[-+]?[0-9]+)?$")
  foreach(row IN LISTS rows)
    string(REPLACE "," ";" f "${row}")
    list(GET f 0 depth)
    list(GET f 2 anatomy)
    list(GET f 3 estimator)
    list(GET f 4 mean)
    list(GET f 5 max)
    list(GET f 6 n)
    if(NOT mean MATCHES "${number}" OR NOT max MATCHES "${number}" OR NOT n GREATER 0)
      string(APPEND failed "${world}: indentation row '${row}' not finite; ")
    endif()
  endforeach()
endif()
string(APPEND all_verdicts "${world}: ${verdicts}")
endforeach()
if(failed)
  message(FATAL_ERROR "reference app goals: ${failed}")
endif()
message("reference app goals met: ${all_verdicts}")
