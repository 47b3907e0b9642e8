# SPDX-License-Identifier: MIT
# Per-frame latency: the library's pipeline and the stock PCL chain in one binary, one run.
add_executable(asee_bench bench_frame.cpp)
target_link_libraries(asee_bench PRIVATE asee::asee asee::parallel asee_project_flags benchmark::benchmark ${PCL_LIBRARIES})
target_link_libraries(asee_bench PRIVATE asee_sim)
target_include_directories(asee_bench SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# The same chain from Open3D (BM_Frame/open3d_reference*), in the same translation unit. What
# Open3D::Open3D 0.16.1 (Debian's libopen3d-dev, Open3DTargets.cmake) puts on a consumer:
#   INTERFACE_COMPILE_DEFINITIONS _GLIBCXX_USE_CXX11_ABI=1: g++ 12's default, so no libstdc++ ABI change;
#   INTERFACE_COMPILE_FEATURES cxx_std_14 (we build C++17); no INTERFACE_COMPILE_OPTIONS (no -m flags,
#   no -march), no EIGEN_* definitions; its headers define no EIGEN_* macro (outside CUDA .cuh files).
#   It takes the system Eigen 3.4 (find_dependency(Eigen3), Eigen3::Eigen as we do), and
#   libOpen3D.so.0.16.1 holds no ymm or zmm register (objdump -d): built for baseline x86-64 like
#   this build, so Eigen's alignment (16 bytes) is the same on both sides of every call.
# Nothing changes Eigen's ABI: no separate translation unit is needed for the Open3D chain.
if(ASEE_OPEN3D)
  target_compile_definitions(asee_bench PRIVATE ASEE_BENCH_OPEN3D)
  target_link_libraries(asee_bench PRIVATE Open3D::Open3D ${OpenMP_CXX_LIBRARIES})
endif()
