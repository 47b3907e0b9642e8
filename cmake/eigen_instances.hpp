// SPDX-License-Identifier: MIT
// Build-time only, never installed. The project's own tests, examples and benchmarks are
// compiled with `-include` of this file: the Eigen solvers below are instantiated once, in
// cmake/eigen_instances.cpp, and every other translation unit skips them. The 9x9 generalized
// eigensolver of TipSurfaceNormal's quadric fit is half of the compile time of any file that
// runs the pipeline (g++ 12 -O2: 47 s with it, 23 s without). Consumers of the header-only
// library never see this.
#pragma once

#include <Eigen/Eigenvalues>

extern template class Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>>;
