// SPDX-License-Identifier: MIT
// Teleoperation and composition of the commanded body twist of eq. (7):
// [v_tx, v_ty, v_tz, omega_nx, omega_ny, omega_nz] (linear first), probe frame.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "asee/core/status.hpp"

namespace asee {

/// Joystick axes, each in [-1, 1] (values outside are clamped).
template <class Scalar>
struct JoystickAxes {
  Scalar x = 0;      ///< slide along probe x [-]
  Scalar y = 0;      ///< slide along probe y [-]
  Scalar twist = 0;  ///< rotation about the probe's long axis z [-]
};

/// Settings of the joystick mapping (paper Sec. II-E: x-y slide and rotation about the long
/// axis come from a 3-DoF joystick; it gives no scaling). Defaults: this library's choice.
struct TeleopSettings {
  /// Dead zone on each axis [-], in [0, 1). Library choice.
  double dead_zone = 0.1;
  /// Slide speed at full deflection [m/s]. Library choice.
  double max_slide_speed = 0.02;
  /// Twist rate at full deflection [rad/s]. Library choice.
  double max_twist_rate = 0.3;
};

/// Dead zone with rescaling: 0 for |a| <= dz, then linear from 0 to 1 at |a| = 1, so the
/// map is continuous. Input clamped to [-1, 1]. Returns 0 for non-finite input.
template <class Scalar>
Scalar apply_dead_zone(Scalar a, Scalar dz) {
  using std::abs;
  using std::isfinite;
  if (!isfinite(a) || !isfinite(dz) || dz < Scalar(0) || dz >= Scalar(1)) return Scalar(0);
  if (a > Scalar(1)) a = Scalar(1);
  if (a < Scalar(-1)) a = Scalar(-1);
  const Scalar m = abs(a);
  if (m <= dz) return Scalar(0);
  const Scalar s = (m - dz) / (Scalar(1) - dz);
  return a > 0 ? s : -s;
}

/// Joystick to (v_tx [m/s], v_ty [m/s], omega_nz [rad/s]) in the probe frame.
/// kNonFiniteInput if any axis is not finite (then all three are 0), kInvalidArgument for a
/// bad setting (all 0).
template <class Scalar>
Status joystick_to_velocity(const JoystickAxes<Scalar>& j, const TeleopSettings& s,
                            Eigen::Matrix<Scalar, 3, 1>& vx_vy_wz) {
  using std::isfinite;
  vx_vy_wz.setZero();
  if (!(isfinite(j.x) && isfinite(j.y) && isfinite(j.twist))) return Status::kNonFiniteInput;
  const Scalar dz = Scalar(s.dead_zone);
  if (!(dz >= 0 && dz < 1) || !isfinite(s.max_slide_speed) || !isfinite(s.max_twist_rate))
    return Status::kInvalidArgument;
  vx_vy_wz << Scalar(s.max_slide_speed) * apply_dead_zone(j.x, dz),
      Scalar(s.max_slide_speed) * apply_dead_zone(j.y, dz), Scalar(s.max_twist_rate) * apply_dead_zone(j.twist, dz);
  return Status::kOk;
}

/// Body twist of eq. (7), linear first [v_tx, v_ty, v_tz, omega_nx, omega_ny, omega_nz]:
/// x-y slide and z twist from the joystick (`vx_vy_wz`), v_tz from the force law,
/// (omega_nx, omega_ny) from the orientation law. Units [m/s] and [rad/s], probe frame.
template <class Scalar>
Eigen::Matrix<Scalar, 6, 1> compose_body_twist(const Eigen::Matrix<Scalar, 3, 1>& vx_vy_wz, Scalar v_z,
                                               const Eigen::Matrix<Scalar, 2, 1>& omega_xy) {
  Eigen::Matrix<Scalar, 6, 1> t;
  t << vx_vy_wz(0), vx_vy_wz(1), v_z, omega_xy(0), omega_xy(1), vx_vy_wz(2);
  return t;
}

}  // namespace asee
