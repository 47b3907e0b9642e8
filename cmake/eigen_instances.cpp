// SPDX-License-Identifier: MIT
// The one instantiation of the solvers that cmake/eigen_instances.hpp declares extern.
#include <Eigen/Eigenvalues>

template class Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix<double, 9, 9>>;
