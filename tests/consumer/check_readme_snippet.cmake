# SPDX-License-Identifier: MIT
# The README's ScanSession block is the compiled file's, line for line: the ```cpp block after
# "<!-- snippet: tests/consumer/readme_session.cpp -->", less its two #include lines, equals the
# lines between "// readme:begin" and "// readme:end" of that file, less two spaces of indent.
#   cmake -DREADME=... -DSOURCE=... -P check_readme_snippet.cmake
file(READ "${README}" readme)
string(FIND "${readme}" "<!-- snippet: tests/consumer/readme_session.cpp -->" at)
if(at EQUAL -1)
  message(FATAL_ERROR "readme snippet: the README has no block marked for tests/consumer/readme_session.cpp")
endif()
string(SUBSTRING "${readme}" ${at} -1 rest)
string(FIND "${rest}" "```cpp\n" open)
string(SUBSTRING "${rest}" ${open} -1 rest)
string(LENGTH "```cpp\n" skip)
string(SUBSTRING "${rest}" ${skip} -1 rest)
string(FIND "${rest}" "```" close)
string(SUBSTRING "${rest}" 0 ${close} block)
string(REGEX REPLACE "^#include[^\n]*\n#include[^\n]*\n" "" block "${block}")

file(READ "${SOURCE}" source)
string(FIND "${source}" "  // readme:begin\n" b)
string(FIND "${source}" "  // readme:end\n" e)
if(b EQUAL -1 OR e EQUAL -1)
  message(FATAL_ERROR "readme snippet: ${SOURCE} has no readme:begin / readme:end markers")
endif()
string(LENGTH "  // readme:begin\n" blen)
math(EXPR from "${b} + ${blen}")
math(EXPR len "${e} - ${from}")
string(SUBSTRING "${source}" ${from} ${len} code)
string(REGEX REPLACE "(^|\n)  " "\\1" code "${code}")
if(NOT block STREQUAL code)
  message(FATAL_ERROR "readme snippet: the README's block differs from ${SOURCE}:\n--- README\n${block}--- source\n${code}")
endif()
message(STATUS "readme snippet: the README's ScanSession block is the compiled one")
