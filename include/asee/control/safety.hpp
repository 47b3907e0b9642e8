// SPDX-License-Identifier: MIT
// Safety limits of the probe controller: force cap, speed limits, watchdogs on the normal and
// on the force reading. Not in the paper (its Sec. IV-C only reports a gentle 3.5 N contact);
// every default below is this library's choice unless stated.
#pragma once

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace asee {

/// Settings of the safety layer.
struct SafetySettings {
  /// Force cap [N] on the contact force F = F_z / cos(tilt), the probe's tilt to the smoothed
  /// normal (at most 60 deg counted): above it the probe retracts along -z and orientation
  /// control pauses. Library choice (about 3x the paper's 3.5 N reference).
  double force_cap = 10.0;
  /// Retraction speed along -z while above the cap [m/s]. Library choice.
  double retract_speed = 0.01;
  /// Limit on the norm of the linear body velocity [m/s]. Library choice (well below
  /// the Panda's 1.7 m/s: patient contact).
  double max_linear_speed = 0.05;
  /// Limit on the norm of the angular body velocity [rad/s]. Library choice (Panda: 2.5 rad/s).
  double max_angular_speed = 1.0;
  /// Watchdog on the normal [s]: with no valid normal for longer, omega_x = omega_y = 0.
  /// Library choice: 0.2 s, six frames at the paper's 30 Hz.
  double normal_timeout = 0.2;
  /// Watchdog on the force reading [s]: an older reading stops z motion. Library choice
  /// (libfranka delivers the force every 1 ms; the pipeline samples it at 30-90 Hz).
  double force_timeout = 0.1;
};

/// True when a reading stamped `stamp` [s] is usable at `now` [s]: both finite and
/// 0 <= now - stamp <= timeout. A stamp in the future is not usable.
template <class Scalar>
bool is_fresh(Scalar stamp, Scalar now, Scalar timeout) {
  using std::isfinite;
  if (!(isfinite(stamp) && isfinite(now) && isfinite(timeout))) return false;
  const Scalar age = now - stamp;
  return age >= Scalar(0) && age <= timeout;
}

/// cos of the largest tilt the force cap corrects for (60 deg): beyond it the division would
/// only amplify noise.
constexpr double kMinCapCos = 0.5;

/// The contact force the cap judges [N]: the skin pushes along its normal and the sensor reads
/// that force's part along probe z, F_z = F cos(tilt), so F = F_z / cos(tilt), with cos(tilt) no
/// smaller than kMinCapCos. `force_z` is the tared reading [N], `cos_tilt` the cosine of the
/// probe's tilt to the normal [-].
template <class Scalar>
Scalar contact_force_along_normal(Scalar force_z, Scalar cos_tilt) {
  using std::max;
  return force_z / max(cos_tilt, Scalar(kMinCapCos));
}

/// Scales v so that |v| <= max (direction kept). Returns true when it scaled.
/// A non-finite v or limit sets v to zero and returns true.
template <class Derived>
bool saturate_norm(Eigen::MatrixBase<Derived>& v, typename Derived::Scalar max) {
  using Scalar = typename Derived::Scalar;
  using std::isfinite;
  const Scalar n = v.norm();
  if (!isfinite(n) || !isfinite(max) || max < Scalar(0)) {
    v.setZero();
    return true;
  }
  if (n > max) {
    v *= max / n;
    return true;
  }
  return false;
}

/// Applies the linear and angular speed limits to a twist [v; omega] (linear first):
/// |v| <= max_linear_speed [m/s], |omega| <= max_angular_speed [rad/s], each scaled on its
/// own. Returns true when either part was scaled.
template <class Scalar>
bool limit_twist(Eigen::Matrix<Scalar, 6, 1>& twist, const SafetySettings& s) {
  auto lin = twist.template head<3>();
  auto ang = twist.template tail<3>();
  const bool a = saturate_norm(lin, Scalar(s.max_linear_speed));
  const bool b = saturate_norm(ang, Scalar(s.max_angular_speed));
  return a || b;
}

}  // namespace asee
