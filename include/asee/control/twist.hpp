// SPDX-License-Identifier: MIT
// Twists and the adjoint map: body (probe) twist to space (base) twist, paper eq. (6).
// Every twist here is linear first, [v; omega], as in eq. (7) and libfranka's O_dP_EE.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace asee {

template <class Scalar>
using Twist = Eigen::Matrix<Scalar, 6, 1>;  ///< [v; omega], linear first: [m/s; rad/s]
template <class Scalar>
using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;
template <class Scalar>
using Isometry3 = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

/// Skew-symmetric matrix [p] with [p] x = p x x.
template <class Scalar>
Eigen::Matrix<Scalar, 3, 3> skew(const Eigen::Matrix<Scalar, 3, 1>& p) {
  Eigen::Matrix<Scalar, 3, 3> s;
  s << 0, -p.z(), p.y(), p.z(), 0, -p.x(), -p.y(), p.x(), 0;
  return s;
}

/// Adjoint of a_T_b for twists ordered linear first [v; omega] (eq. (6)):
///   Ad = [ R  [p]R ]
///        [ 0    R  ]
/// so that V_a = Ad V_b, with R, p the rotation and translation of a_T_b.
template <class Scalar>
Matrix6<Scalar> adjoint(const Isometry3<Scalar>& a_T_b) {
  const Eigen::Matrix<Scalar, 3, 3> R = a_T_b.linear();
  Matrix6<Scalar> ad;
  ad.template topLeftCorner<3, 3>() = R;
  ad.template topRightCorner<3, 3>() = skew<Scalar>(a_T_b.translation()) * R;
  ad.template bottomLeftCorner<3, 3>().setZero();
  ad.template bottomRightCorner<3, 3>() = R;
  return ad;
}

/// Body twist [v_b; omega_b] (linear first, probe frame) to the space twist [v_s; omega_s]
/// (linear first, base frame) of eq. (6): v_s = R v_b + p x (R omega_b), omega_s = R omega_b.
/// v_s is the velocity of the body-fixed point at the base origin, not of the probe tip.
template <class Scalar>
Twist<Scalar> body_to_space(const Isometry3<Scalar>& base_T_probe, const Twist<Scalar>& body) {
  const Eigen::Matrix<Scalar, 3, 3> R = base_T_probe.linear();
  Twist<Scalar> s;
  s.template tail<3>() = R * body.template tail<3>();
  s.template head<3>() = R * body.template head<3>() + base_T_probe.translation().cross(s.template tail<3>());
  return s;
}

/// Inverse of body_to_space (Ad^-1 = [R^T, -R^T [p]; 0, R^T]), linear first both sides.
template <class Scalar>
Twist<Scalar> space_to_body(const Isometry3<Scalar>& base_T_probe, const Twist<Scalar>& space) {
  const Eigen::Matrix<Scalar, 3, 3> Rt = base_T_probe.linear().transpose();
  Twist<Scalar> b;
  b.template tail<3>() = Rt * space.template tail<3>();
  b.template head<3>() = Rt * (space.template head<3>() - base_T_probe.translation().cross(space.template tail<3>()));
  return b;
}

/// Body twist [v_b; omega_b] (linear first) to the probe-tip velocity in the base frame
/// [p_dot; omega] = [R v_b; R omega_b] (linear first): the form of libfranka's O_dP_EE when
/// its end effector is set to the probe tip, and what the geometric Jacobian J_tip q_dot gives.
template <class Scalar>
Twist<Scalar> body_to_tip_base(const Isometry3<Scalar>& base_T_probe, const Twist<Scalar>& body) {
  const Eigen::Matrix<Scalar, 3, 3> R = base_T_probe.linear();
  Twist<Scalar> t;
  t.template head<3>() = R * body.template head<3>();
  t.template tail<3>() = R * body.template tail<3>();
  return t;
}

}  // namespace asee
