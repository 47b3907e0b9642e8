// SPDX-License-Identifier: MIT
// franka::RobotState -> asee's inputs: the joint positions, the contact force along the probe
// axis, the probe tip's pose as the robot reports it, and the end-effector frame that makes
// the robot's EE the probe tip. Allocation-free; called from the 1 kHz callback.
#pragma once

#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <franka/robot_state.h>

namespace asee_franka {

using Vector7 = Eigen::Matrix<double, 7, 1>;

/// A libfranka 4x4 pose (column-major, as in RobotState::O_T_EE) as an isometry.
inline Eigen::Isometry3d pose_of(const std::array<double, 16>& column_major) {
  Eigen::Isometry3d T;
  T.matrix() = Eigen::Map<const Eigen::Matrix4d>(column_major.data());
  return T;
}

/// An isometry as a libfranka 4x4 pose (column-major).
inline std::array<double, 16> column_major_of(const Eigen::Isometry3d& T) {
  std::array<double, 16> a{};
  Eigen::Map<Eigen::Matrix4d>(a.data()) = T.matrix();
  return a;
}

/// Measured joint positions [rad].
inline Vector7 joint_positions(const franka::RobotState& s) { return Eigen::Map<const Vector7>(s.q.data()); }

/// NE_T_EE for Robot::setEE that makes the end effector the probe tip: F_T_EE = F_T_NE NE_T_EE
/// = flange_T_probe, whatever nominal end effector (F_T_NE) is configured in Desk.
inline std::array<double, 16> ne_T_ee_for_probe(const franka::RobotState& s, const Eigen::Isometry3d& flange_T_probe) {
  return column_major_of(pose_of(s.F_T_NE).inverse() * flange_T_probe);
}

/// Rotation from the stiffness frame K into the probe frame: probe_R_K = (F_R_probe)^T F_R_EE
/// EE_R_K. Identity once the EE is the probe tip and K = EE (Robot::setK(identity)).
inline Eigen::Matrix3d probe_R_K(const franka::RobotState& s, const Eigen::Isometry3d& flange_T_probe) {
  return flange_T_probe.linear().transpose() * pose_of(s.F_T_EE).linear() * pose_of(s.EE_T_K).linear();
}

/// Contact force along the probe axis for asee [N]: F_z > 0 when the probe presses into the body.
///
/// Source: K_F_ext_hat_K, the external wrench the robot estimates "acting on stiffness frame,
/// expressed relative to the stiffness frame", with libfranka's sign (robot_state.h, 0.9.2):
/// "Forces applied by the robot to the environment are positive, while forces applied by the
/// environment on the robot are negative." Probe z points along the probe into the body. When
/// the probe presses on the skin, the robot pushes the body along +z, so with K = EE = probe tip
/// K_F_ext_hat_K[2] > 0; the skin's reaction on the probe points along -z, and libfranka
/// reports the opposite of it. Hence F_z = +(probe_R_K f_K).z, no sign flip; the torque part is
/// not used (the force is the same at every point of the probe).
///
/// libfranka zeroes the whole wrench "when near or in a singularity"; an estimate that is
/// exactly zero in all six components is never a measurement, so it is reported as NaN (no
/// reading): asee then stops motion along z and faults if it lasts, instead of reading "no
/// contact" and pressing on.
inline double force_along_probe_z(const franka::RobotState& s, const Eigen::Matrix3d& probe_R_K) {
  bool all_zero = true;
  for (double w : s.K_F_ext_hat_K) all_zero = all_zero && w == 0.0;
  if (all_zero) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d f_K(s.K_F_ext_hat_K[0], s.K_F_ext_hat_K[1], s.K_F_ext_hat_K[2]);
  return probe_R_K.row(2).dot(f_K);
}

}  // namespace asee_franka
