// SPDX-License-Identifier: MIT
// Robot side of the Franka tests: an arm that executes velocity commands exactly, and a skin
// spring under the probe. A Cartesian velocity command O_dP_EE (EE = probe tip) becomes joint
// motion through the undamped minimum-norm inverse of the tip Jacobian (Eigen's
// CompleteOrthogonalDecomposition, independent of asee's own pseudoinverse code), as the
// robot's own inverse does away from singularities; a joint velocity command is integrated.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/QR>

#include "asee/robot/serial_kinematics.hpp"

namespace asee_franka_test {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector7 = Eigen::Matrix<double, 7, 1>;

/// Joint positions of Franka's "ready" pose [rad].
inline Vector7 ready_pose() {
  return (Vector7() << 0.0, -0.785398163, 0.0, -2.35619449, 0.0, 1.57079633, 0.785398163).finished();
}

/// An arm whose end effector is the probe tip (flange_T_probe), at joint positions q [rad].
class ArmPlant {
 public:
  ArmPlant(const Eigen::Isometry3d& flange_T_probe, const Vector7& q0) : kin_(asee::franka_kinematics(), flange_T_probe), q_(q0) {}

  const Vector7& q() const { return q_; }
  Eigen::Isometry3d base_T_tip() const {
    Eigen::Isometry3d T;
    kin_.forward(q_, T);
    return T;
  }
  /// Tip Jacobian at q, linear first [m/rad; -].
  Eigen::Matrix<double, 6, 7> jacobian() const {
    Eigen::Matrix<double, 6, 7> J;
    Eigen::Isometry3d T;
    kin_.jacobian(q_, J, T);
    return J;
  }
  /// Joint velocities the robot's undamped minimum-norm inverse gives for a tip velocity
  /// [p_dot; omega] in the base frame [m/s; rad/s].
  Vector7 joint_velocity_of(const Vector6& tip_twist_base) const {
    const Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 6, 7>> cod(jacobian());
    return cod.solve(tip_twist_base);
  }
  /// One period dt [s] of a joint velocity command [rad/s].
  void apply_joint_velocity(const Vector7& qdot, double dt) { q_ += dt * qdot; }

 private:
  asee::SerialKinematics<double> kin_;
  Vector7 q_;
};

/// A flat skin patch: the plane through `point` with outward normal `normal_out` (out of the
/// body, toward the probe), stiffness [N/m].
struct SkinSpring {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal_out = Eigen::Vector3d::UnitZ();
  double stiffness = 1000.0;  ///< [N/m] (1 N/mm)

  /// Depth of the tip below the surface [m] (> 0 in contact).
  double penetration(const Eigen::Vector3d& tip_base) const { return -normal_out.dot(tip_base - point); }
  /// Force the skin applies on the probe tip, base frame [N].
  Eigen::Vector3d force_on_probe_base(const Eigen::Vector3d& tip_base) const {
    const double d = penetration(tip_base);
    return d > 0 ? Eigen::Vector3d(stiffness * d * normal_out) : Eigen::Vector3d::Zero();
  }
};

}  // namespace asee_franka_test
