# SPDX-License-Identifier: MIT
# asee_handeye FILE: Park–Martin eye-in-hand calibration from a text file of pose pairs.
add_executable(asee_handeye asee_handeye.cpp)
target_link_libraries(asee_handeye PRIVATE asee::asee asee_project_flags)
