// SPDX-License-Identifier: MIT
// What counts as a rigid motion a_T_b wherever a rig transform is taken in (rig.json, the ROS
// parameters, PerceptionPipeline::set_rig): finite, a rotation orthonormal within
// kOrthonormalTolerance, and no reflection.
#pragma once

#include <Eigen/Geometry>

namespace asee {

/// Largest |R^T R - I| entry a rig rotation may have [1]; such a rotation is re-orthonormalized.
constexpr double kOrthonormalTolerance = 1e-4;

/// max |R^T R - I| over the entries [1] (0 for an exact rotation).
template <class Derived>
double orthonormal_deviation(const Eigen::MatrixBase<Derived>& R) {
  using M = Eigen::Matrix<typename Derived::Scalar, 3, 3>;
  return static_cast<double>((R.transpose() * R - M::Identity()).cwiseAbs().maxCoeff());
}

/// True when T is finite and its rotation orthonormal within kOrthonormalTolerance with det +1.
template <class S>
bool is_rigid_motion(const Eigen::Transform<S, 3, Eigen::Isometry>& T) {
  const Eigen::Matrix<S, 3, 3> R = T.linear();
  return T.matrix().allFinite() && orthonormal_deviation(R) <= kOrthonormalTolerance && R.determinant() > S(0);
}

}  // namespace asee
