# SPDX-License-Identifier: MIT
# A downstream project: it only knows the installed package.
cmake_minimum_required(VERSION 3.16)
project(asee_consumer LANGUAGES CXX)
find_package(asee 0.1 CONFIG REQUIRED)
add_executable(consumer_app main.cpp)
target_link_libraries(consumer_app PRIVATE asee::asee)
# The opt-in two-thread stages through their own target.
add_executable(consumer_parallel parallel.cpp)
target_link_libraries(consumer_parallel PRIVATE asee::parallel)
