// SPDX-License-Identifier: MIT
// 1 kHz jerk-limited command shaper for the robot side: turns the stepwise velocity commands
// of the 30-90 Hz control loop into a 1 ms sequence that stays inside libfranka's limits.
#pragma once

#include <cmath>
#include <limits>

#include <Eigen/Core>

#include "asee/core/status.hpp"
#include "asee/robot/robot_model.hpp"

namespace asee {

/// Limits of one shaped axis: |v| <= max_vel, |dv/T| <= max_acc, |d^2v/T^2| <= max_jerk.
struct AxisLimits {
  double max_vel = 1.0;   ///< [unit/s]
  double max_acc = 1.0;   ///< [unit/s^2]
  double max_jerk = 1.0;  ///< [unit/s^3]
};

/// Single-axis discrete-time jerk-limited velocity tracker (time-optimal braking plan).
///
/// State: the last commanded velocity v_k and acceleration a_k = (v_k - v_{k-1})/T, exactly
/// the finite differences libfranka checks. Each step picks a_{k+1} in
///   I = [a_k - J T, a_k + J T] intersect [-A, A]
/// as close as possible to the value whose "stopping velocity" v_k + g(a_{k+1}) equals the
/// target, where g(a) is the velocity gained by applying a for one step and then ramping the
/// acceleration down to 0 at full jerk: with m = floor(|a|/(J T)),
///   g(a) = sign(a) T (|a| (m + 1) - J T m (m + 1) / 2)     (continuous, strictly increasing).
/// Why the limits always hold: |j| <= J and |a| <= A by the choice of I. Let
/// S_k = v_k + g(a_k) - T a_k be the velocity at which the axis comes to rest in acceleration
/// if it brakes from now on. Braking (|a| reduced by J T, or set to 0 when |a| < J T) is always
/// in I and keeps S unchanged, since g(a) - g(a - J T) = T a. The chosen a_{k+1} is the point
/// of I nearest the one giving S = target, so, g being increasing, S_{k+1} lies between S_k and
/// the target (clamped to [-V, V]); by induction |S| <= V. While a >= 0, v rises monotonically
/// and v <= S, and it cannot fall below its previous value (symmetric for a < 0), so |v| <= V.
/// For a constant target the plan never overshoots and ends on the target exactly (the last
/// step, and any crossing by rounding only, is snapped to it). In floating point the limits hold
/// to the velocity grid: a few ulps of V per step, and never finer than the denormal spacing
/// (4.9e-324) when the limits are so small that velocities are denormal.
template <class Scalar>
class AxisShaper {
 public:
  explicit AxisShaper(AxisLimits lim = {}, Scalar period = Scalar(0.001)) { configure(lim, period); }

  /// kInvalidArgument (limits unchanged) unless all limits and the period are finite and > 0.
  Status configure(AxisLimits lim, Scalar period) {
    using std::isfinite;
    const Scalar V = Scalar(lim.max_vel), A = Scalar(lim.max_acc), J = Scalar(lim.max_jerk);
    if (!(isfinite(V) && isfinite(A) && isfinite(J) && isfinite(period)) || !(V > 0 && A > 0 && J > 0 && period > 0))
      return Status::kInvalidArgument;
    V_ = V;
    A_ = A;
    J_ = J;
    T_ = period;
    return Status::kOk;
  }

  /// Sets the state (velocity [unit/s], acceleration [unit/s^2]); zero by default.
  void reset(Scalar v = 0, Scalar a = 0) {
    v_ = v;
    a_ = a;
  }

  /// One period: moves toward `target` (clamped to [-V, V]; a non-finite target is taken as 0,
  /// i.e. a smooth stop, and returns kNonFiniteInput). Returns the new velocity in `v_out`.
  Status step(Scalar target, Scalar& v_out) {
    using std::isfinite;
    Status st = Status::kOk;
    if (!isfinite(target)) {
      target = 0;
      st = Status::kNonFiniteInput;
    }
    if (target > V_) target = V_;
    if (target < -V_) target = -V_;
    const Scalar dj = J_ * T_;  // max change of a per step
    Scalar lo = a_ - dj, hi = a_ + dj;
    if (lo < -A_) lo = -A_;
    if (hi > A_) hi = A_;
    const Scalar e = target - v_;
    const Scalar a_star = g_inverse(e);
    Scalar a = a_star;
    if (a < lo) a = lo;
    if (a > hi) a = hi;
    Scalar v_next = v_ + T_ * a;
    using std::abs;
    // Final step of a plan: the unclamped choice lands on the target; snap it exactly.
    if (a == a_star && abs(a_star) <= dj) v_next = target;
    // A crossing of the target by rounding only (a few ulps) is snapped too: never overshoot.
    const Scalar ulps = Scalar(64) * Eigen::NumTraits<Scalar>::epsilon() * (abs(target) + V_);
    if ((v_next - target) * (v_ - target) < Scalar(0) && abs(v_next - target) <= ulps) v_next = target;
    // Guard the velocity limit against rounding.
    if (v_next > V_) v_next = V_;
    if (v_next < -V_) v_next = -V_;
    a_ = (v_next - v_) / T_;
    v_ = v_next;
    v_out = v_;
    return st;
  }

  Scalar velocity() const { return v_; }
  Scalar acceleration() const { return a_; }

  /// g(a) of the class comment [unit/s].
  Scalar g(Scalar a) const {
    using std::abs;
    using std::floor;
    const Scalar dj = J_ * T_;
    const Scalar m = floor(abs(a) / dj);
    const Scalar r = T_ * (abs(a) * (m + 1) - dj * m * (m + 1) / 2);
    return a < 0 ? -r : r;
  }

 private:
  /// The acceleration a with g(a) = e (g is strictly increasing and piecewise linear).
  Scalar g_inverse(Scalar e) const {
    using std::abs;
    using std::floor;
    using std::sqrt;
    const Scalar dj = J_ * T_;
    const Scalar E = abs(e);
    if (!(E > 0)) return 0;       // on the target: g(0) = 0
    const Scalar unit = dj * T_;  // g(m dj) = unit m (m+1)/2
    Scalar m = floor((sqrt(Scalar(1) + Scalar(8) * E / unit) - Scalar(1)) / Scalar(2));
    if (m < 0) m = 0;
    // unit underflowed to 0 or E / unit overflowed (a jerk limit tiny for the velocity range):
    // the plan has no end, so ask for all the acceleration there is; step() clamps it to I.
    if (!std::isfinite(m)) {
      const Scalar inf = std::numeric_limits<Scalar>::infinity();
      return e < 0 ? -inf : inf;
    }
    // Fix rounding so that g(m dj) <= E < g((m+1) dj): one or two steps from the estimate. Only
    // while m is an exact integer count (beyond 1 / epsilon, m -= 1 and m += 1 do nothing), and
    // with a bound on the steps so that no rounding of denormal limits can make it loop.
    if (m < Scalar(1) / Eigen::NumTraits<Scalar>::epsilon()) {
      for (int k = 0; k < 64 && m > 0 && unit * m * (m + 1) / 2 > E; ++k) m -= 1;
      for (int k = 0; k < 64 && unit * (m + 1) * (m + 2) / 2 <= E; ++k) m += 1;
    }
    Scalar a = E / (T_ * (m + 1)) + dj * m / 2;
    return e < 0 ? -a : a;
  }

  Scalar V_ = 1, A_ = 1, J_ = 1, T_ = Scalar(0.001);
  Scalar v_ = 0, a_ = 0;
};

/// Limits of the Cartesian shaper. Defaults: Franka Panda Cartesian limits (FCI docs,
/// "Limits for Panda": translation 1.7 m/s, 13 m/s^2, 6500 m/s^3; rotation 2.5 rad/s,
/// 25 rad/s^2, 12500 rad/s^3); cartesian_shaper_settings() gives them for any RobotModel.
/// These limits say nothing of the joints: at the probe tip the Cartesian maxima can need
/// joint accelerations several times the joint limits. To command a Franka, stream through
/// JointSpaceShaper (joint_space_shaper.hpp), which keeps both within the robot's limits.
struct CartesianShaperSettings {
  double max_lin_vel = 1.7;      ///< [m/s]
  double max_lin_acc = 13.0;     ///< [m/s^2]
  double max_lin_jerk = 6500.0;  ///< [m/s^3]
  double max_rot_vel = 2.5;      ///< [rad/s]
  double max_rot_acc = 25.0;     ///< [rad/s^2]
  double max_rot_jerk = 12500.0; ///< [rad/s^3]
  double period = 0.001;         ///< command period [s] (libfranka: 1 ms)
};

/// The robot model's Cartesian limits times `fraction` (in (0, 1]) as shaper settings.
inline CartesianShaperSettings cartesian_shaper_settings(const RobotModel& m, double fraction = 1.0) {
  CartesianShaperSettings s;
  const CartesianLimits& c = m.cartesian;
  s.max_lin_vel = fraction * c.max_lin_vel;
  s.max_lin_acc = fraction * c.max_lin_acc;
  s.max_lin_jerk = fraction * c.max_lin_jerk;
  s.max_rot_vel = fraction * c.max_rot_vel;
  s.max_rot_acc = fraction * c.max_rot_acc;
  s.max_rot_jerk = fraction * c.max_rot_jerk;
  return s;
}

/// Shapes a twist [v; omega] (linear first, e.g. libfranka's O_dP_EE) at 1 kHz.
/// Per-axis shaping: each of the 3 linear axes gets limit / sqrt(3) (velocity, acceleration
/// and jerk), and the same for the 3 angular axes, so the Euclidean norms of the linear and
/// angular velocity, acceleration and jerk also stay within the limits above. Axes are shaped
/// independently, so the direction of a large change may bend while it is being tracked.
template <class Scalar>
class CartesianCommandShaper {
 public:
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;

  explicit CartesianCommandShaper(CartesianShaperSettings s = {}) { configure(s); }

  /// kInvalidArgument (nothing changed) for a non-positive or non-finite limit or period.
  /// Keeps the current state.
  Status configure(CartesianShaperSettings s) {
    using std::sqrt;
    const double k = 1.0 / sqrt(3.0);
    const AxisLimits lin{s.max_lin_vel * k, s.max_lin_acc * k, s.max_lin_jerk * k};
    const AxisLimits rot{s.max_rot_vel * k, s.max_rot_acc * k, s.max_rot_jerk * k};
    AxisShaper<Scalar> probe;
    if (probe.configure(lin, Scalar(s.period)) != Status::kOk || probe.configure(rot, Scalar(s.period)) != Status::kOk)
      return Status::kInvalidArgument;
    for (int i = 0; i < 6; ++i) axes_[i].configure(i < 3 ? lin : rot, Scalar(s.period));
    settings_ = s;
    return Status::kOk;
  }

  /// Sets the shaped state to `v` with zero acceleration (default: at rest).
  void reset(const Vector6& v = Vector6::Zero()) {
    for (int i = 0; i < 6; ++i) axes_[i].reset(v.allFinite() ? v(i) : Scalar(0));
    target_.setZero();
  }

  /// New stepwise target twist [v; omega] (linear first, [m/s; rad/s]), e.g. from the
  /// 30-90 Hz controller. A non-finite target is replaced by zero (smooth stop) and returns
  /// kNonFiniteInput.
  Status set_target(const Vector6& target) {
    if (!target.allFinite()) {
      target_.setZero();
      return Status::kNonFiniteInput;
    }
    target_ = target;
    return Status::kOk;
  }

  /// One 1 ms step: writes the shaped twist [v; omega] (linear first) to send to the robot.
  Status step(Vector6& out) {
    for (int i = 0; i < 6; ++i) {
      Scalar v;
      axes_[i].step(target_(i), v);
      out(i) = v;
    }
    return Status::kOk;
  }

  const Vector6& target() const { return target_; }
  const CartesianShaperSettings& settings() const { return settings_; }

 private:
  CartesianShaperSettings settings_{};
  AxisShaper<Scalar> axes_[6];
  Vector6 target_ = Vector6::Zero();
};

}  // namespace asee
