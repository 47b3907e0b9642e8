# SPDX-License-Identifier: MIT
# Per-frame latency: the library's pipeline and the stock PCL chain in one binary, one run.
add_executable(asee_bench bench_frame.cpp)
target_link_libraries(asee_bench PRIVATE asee::asee asee::parallel asee_project_flags benchmark::benchmark ${PCL_LIBRARIES})
target_include_directories(asee_bench PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_include_directories(asee_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
