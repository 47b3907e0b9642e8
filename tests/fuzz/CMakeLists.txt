# SPDX-License-Identifier: MIT
# libFuzzer targets (ASEE_BUILD_FUZZERS=ON, clang only). Built in a separate clang build
# directory by tests/fuzz/run_fuzzers.sh; the normal g++ build never sees them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "asee: ASEE_BUILD_FUZZERS needs clang (libFuzzer); CMAKE_CXX_COMPILER is "
                      "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}. Use tests/fuzz/run_fuzzers.sh.")
endif()

set(_asee_fuzz_flags -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
foreach(_t fuzz_perception fuzz_control fuzz_readers)
  add_executable(${_t} ${_t}.cpp)
  # Header-only, not asee_project_flags: that links the precompiled asee::instances, which libFuzzer
  # would then neither instrument nor cover (the surface fits, the joint guard).
  target_link_libraries(${_t} PRIVATE asee::asee)
  target_compile_options(${_t} PRIVATE -Wall -Wextra -Wpedantic ${_asee_fuzz_flags} -gline-tables-only -UNDEBUG)
  target_link_options(${_t} PRIVATE ${_asee_fuzz_flags})
endforeach()
# The readers are the optional asee::io component (its rig reader parses with nlohmann_json).
if(NOT TARGET asee::io)
  message(FATAL_ERROR "asee: fuzz_readers needs asee::io (nlohmann_json, Debian: nlohmann-json3-dev)")
endif()
target_link_libraries(fuzz_readers PRIVATE asee::io)
