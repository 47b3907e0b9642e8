# SPDX-License-Identifier: MIT
# docs/settings.md from asee_settings: -DBIN=<asee_settings> -DDOC=<docs/settings.md>
# -DMODE=write (rewrite it) or check (fail, naming the command, when it differs).
execute_process(COMMAND "${BIN}" OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "asee_settings failed (${rc})")
endif()
if(MODE STREQUAL "write")
  file(WRITE "${DOC}" "${out}")
  return()
endif()
file(READ "${DOC}" committed)
if(NOT committed STREQUAL out)
  message(FATAL_ERROR "${DOC} is stale: run cmake --build <build> --target settings_doc")
endif()
message(STATUS "${DOC} matches the settings' description")
