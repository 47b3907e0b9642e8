// SPDX-License-Identifier: MIT
// PD orientation law of A-SEE 2.0 (paper eq. (2)): tilts the probe z axis onto the skin normal
// with the two rotational DoF omega_x and omega_y of the probe frame.
#pragma once

#include <cmath>

#include <Eigen/Core>

#include "asee/core/status.hpp"

namespace asee {

/// Settings of OrientationLaw. The paper (eq. (2)) gives no gain values ("empirically tuned");
/// the defaults are this library's choice, checked by the closed-loop test at 30 Hz.
struct OrientationLawSettings {
  /// Proportional gain K_p [1/s] (angle error [rad] -> rate [rad/s]); library choice, tuned in
  /// the simulated rig's expt. A1 (30 Hz frames one frame old, window-7 moving average).
  double kp = 4.0;
  /// Derivative gain K_d [-] (error rate [rad/s] -> rate [rad/s]); library choice.
  double kd = 0.05;
  /// Saturation of the norm of (omega_x, omega_y) [rad/s]; library choice (gentle for contact).
  double max_rate = 1.0;
  /// The normal's stated uncertainty (1 sigma RMS angle) above which the tilt slows, linearly
  /// to none at sigma_hold [rad] (1 deg; the tip estimator states 0.3-0.5 deg on a plane or a
  /// torso, 0.9-1.4 on a forearm pressed in).
  double sigma_slow = 0.017453292519943295;
  /// At or above it the tilt holds (flag `uncertain`, status kUncertain) [rad] (1.6 deg, below
  /// the tip estimator's own 1.65 deg limit).
  double sigma_hold = 0.027925268031909273;
};

/// The share of eq. (2)'s rate the tilt keeps at a normal's uncertainty sigma [rad]: 1 up to
/// sigma_slow, falling linearly to 0 at sigma_hold; 0 for a non-finite sigma.
inline double uncertainty_share(double sigma, const OrientationLawSettings& s) {
  if (!(sigma <= s.sigma_hold)) return 0.0;  // also NaN
  if (sigma <= s.sigma_slow) return 1.0;
  return (s.sigma_hold - sigma) / (s.sigma_hold - s.sigma_slow);
}

/// The two tilt angles of the paper's eq. (2), both [rad], in (-pi/2, pi/2) for n_z > 0.
template <class Scalar>
struct TiltAngles {
  Scalar in_plane = 0;      ///< x-z plane: atan2(n_x, n_z) [rad]
  Scalar out_of_plane = 0;  ///< y-z plane: atan2(n_y, n_z) [rad]
};

/// Tilt angles of a normal expressed in the probe frame (`normal_probe`, any length > 0).
/// in_plane = atan2(n_x, n_z) is the angle from probe z to the normal's projection on the x-z
/// plane; out_of_plane = atan2(n_y, n_z) the same on the y-z plane. Both are zero at the goal.
template <class Scalar>
TiltAngles<Scalar> tilt_angles(const Eigen::Matrix<Scalar, 3, 1>& normal_probe) {
  using std::atan2;
  return {atan2(normal_probe.x(), normal_probe.z()), atan2(normal_probe.y(), normal_probe.z())};
}

/// PD law of eq. (2).
///
/// Convention (the paper's index labels are ambiguous; the closed-loop test decides):
///   e_xz = atan2(n_x, n_z)  (in-plane error),   e_yz = atan2(n_y, n_z)  (out-of-plane error)
///   omega_y = +(K_p e_xz + K_d de_xz/dt)
///   omega_x = -(K_p e_yz + K_d de_yz/dt)
/// with n = normal_probe and omega the angular velocity of the probe in the probe frame
/// [rad/s]. A rotation about +y turns probe z toward +x, one about +x turns it toward -y, so
/// both signs turn probe z onto n. With the normal fixed in space, dn/dt = -omega x n and
/// d(n_z)/dt = omega_y n_x - omega_x n_y >= 0, so 1 - n_z decreases while n_z > 0.
/// The derivative is the backward difference over the control interval dt [s]. The first call
/// after reset(), or after any rejected call, has no derivative term (no derivative kick).
/// The output (omega_x, omega_y) is saturated in norm to max_rate (direction kept).
template <class Scalar>
class OrientationLaw {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  explicit OrientationLaw(OrientationLawSettings s = {}) : settings_(s) {}

  /// Forgets the previous error: the next call has no derivative term.
  void reset() { has_prev_ = false; }

  /// Computes omega_xy = (omega_x, omega_y) [rad/s] in the probe frame from `normal_probe`
  /// (normal in the probe frame, z >= 0 by eq. (1); any length > 0) and dt [s].
  /// Returns kNonFiniteInput / kDegenerate (zero-length or n_z <= 0) / kInvalidArgument
  /// (dt <= 0 or not finite, or invalid gains): omega_xy = 0 and the derivative memory is
  /// dropped, so the next valid call has no derivative kick. `saturated` (optional) tells
  /// whether the rate limit was active.
  Status update(const Vector3& normal_probe, Scalar dt, Vector2& omega_xy, bool* saturated = nullptr) {
    using std::isfinite;
    omega_xy.setZero();
    if (saturated) *saturated = false;
    const Scalar kp = Scalar(settings_.kp), kd = Scalar(settings_.kd), wmax = Scalar(settings_.max_rate);
    if (!(isfinite(kp) && isfinite(kd) && isfinite(wmax)) || kp < 0 || kd < 0 || !(wmax >= 0)) {
      has_prev_ = false;
      return Status::kInvalidArgument;
    }
    if (!normal_probe.allFinite()) {
      has_prev_ = false;
      return Status::kNonFiniteInput;
    }
    if (!(normal_probe.z() > Scalar(0))) {  // eq. (1) gives z >= 0; z = 0 is 90 deg off, no PD
      has_prev_ = false;
      return Status::kDegenerate;
    }
    if (!(isfinite(dt) && dt > Scalar(0))) {
      has_prev_ = false;
      return Status::kInvalidArgument;
    }
    const TiltAngles<Scalar> e = tilt_angles(normal_probe);
    Scalar d_xz = 0, d_yz = 0;
    if (has_prev_) {
      d_xz = (e.in_plane - prev_.in_plane) / dt;
      d_yz = (e.out_of_plane - prev_.out_of_plane) / dt;
    }
    prev_ = e;
    has_prev_ = true;
    Vector2 w(-(kp * e.out_of_plane + kd * d_yz), kp * e.in_plane + kd * d_xz);  // eq. (2)
    const Scalar norm = w.norm();
    if (!isfinite(norm)) {
      has_prev_ = false;
      return Status::kNonFiniteInput;
    }
    if (norm > wmax) {
      w *= wmax / norm;
      if (saturated) *saturated = true;
    }
    omega_xy = w;
    return Status::kOk;
  }

  const OrientationLawSettings& settings() const { return settings_; }
  OrientationLawSettings& settings() { return settings_; }

 private:
  OrientationLawSettings settings_;
  TiltAngles<Scalar> prev_{};
  bool has_prev_ = false;
};

}  // namespace asee
