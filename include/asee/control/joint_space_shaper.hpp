// SPDX-License-Identifier: MIT
// 1 kHz command stream for an arm (a Franka, or any RobotModel), shaped in joint space so that the
// robot's own joint limits hold whichever interface carries it. Each 1 ms period it takes the
// measured joints, recomputes the undamped inverse of eq. (5) (as the robot does for a Cartesian
// command) and bounds the target through the joint guard. A twist line then moves toward the
// guard's twist along a straight line in twist space, no faster than every joint can follow and
// than the tip's acceleration limits allow; its joint image J^+(q) V_line (plus the guard's
// null-space term) is what each joint's jerk-limited AxisShaper tracks. The tip twist J(q) q_dot
// thus passes from one command to the next along a line instead of each joint finishing on its own
// (which bends the twist: the tip translates while the probe turns about it). The Cartesian command
// is J(q) q_dot: the robot's own inverse gives back q_dot (J J^+ = I away from singularities), so
// its joint velocity, acceleration and jerk are the shaped ones. Fixed-size Eigen only: step()
// makes no heap allocation.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "asee/control/command_path.hpp"
#include "asee/control/command_shaper.hpp"
#include "asee/control/controller_settings.hpp"
#include "asee/control/joint_guard.hpp"
#include "asee/control/safety.hpp"
#include "asee/core/status.hpp"
#include "asee/robot/robot_model.hpp"
#include "asee/robot/serial_kinematics.hpp"

namespace asee {

/// Settings of JointSpaceShaper. Library choices, each with its reason. The arm, the tool and
/// the path are the controller's (ProbeControllerSettings::robot, flange_T_probe, path).
struct JointShaperSettings {
  /// Share of the robot's joint acceleration and jerk limits the stream may use [-].
  double joint_fraction = 0.5;
  /// Share of the robot's Cartesian acceleration and jerk limits the stream may use [-]. The
  /// twist line's step is bounded by it directly (|dV_lin| <= fraction * a_lin T, |dV_rot| <=
  /// fraction * a_rot T). The joint jerk limits, and the joint-space line's accelerations, are
  /// derived from it: sum_i r_i |x_i| <= fraction * limit_lin and sum_i |x_i| <= fraction *
  /// limit_rot, with r_i a bound on the tip's distance from joint axis i. The rest is left to
  /// the velocity-product terms (J_dot q_dot), small at probe speeds.
  double cartesian_fraction = 0.5;
  /// Share of the Cartesian velocity limits a command may use [-].
  double cartesian_velocity_fraction = 0.5;
  /// Share of each joint's acceleration limit at which the twist line (or, for a joint target
  /// or without a usable inverse, the straight line in joint-velocity space) moves [-], in
  /// (0, 1]: the rest is the AxisShapers' room to follow J^+(q) changing under the line.
  /// Without the line every joint chased the guard's target on its own, the small changes
  /// finished first, and while the probe turned about its tip the tip translated at up to 10x
  /// the commanded speed, into the skin (tests/safety sweep: 50-59 N against a 10 N cap).
  /// The line is kept inside the guard's bounds at the measured q, so a joint braking toward
  /// its soft limit is never held back by the others.
  double sync_fraction = 0.9;
  /// Share of each joint's room (sync_fraction of its acceleration, per period) that J^+(q)
  /// changing under the twist line may take before the line slows [-], in (0, 1]; the line's
  /// own steps keep the rest (limit_for_drift).
  double drift_fraction = 0.5;
  double period = 0.001;  ///< [s] (libfranka: 1 ms)
  JointGuardSettings guard{};
};

/// Output of one 1 ms period.
struct JointShaperOutput {
  Eigen::Matrix<double, 7, 1> qdot = Eigen::Matrix<double, 7, 1>::Zero();  ///< [rad/s]
  /// J(q) qdot: probe-tip velocity in the base frame, [v; omega] (linear first) [m/s; rad/s].
  Eigen::Matrix<double, 6, 1> tip_twist_base = Eigen::Matrix<double, 6, 1>::Zero();
  JointGuardReport guard{};
  Status status = Status::kOk;
};

/// Shapes the latest target (a tip twist from the control loop, or joint velocities, e.g. the
/// return home) into a 1 kHz stream inside the robot model's limits. Call step() every period
/// with the measured joint positions; send qdot (JointVelocities) or tip_twist_base
/// (CartesianVelocities), whichever the controller's `path` says; the other is for logging.
template <class Scalar = double>
class JointSpaceShaper {
 public:
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  using Iso = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

  JointSpaceShaper() { configure(ProbeControllerSettings<Scalar>{}, JointShaperSettings{}); }
  /// The arm, its tool and the path from the controller's settings c: set once, for both.
  JointSpaceShaper(const ProbeControllerSettings<Scalar>& c, const JointShaperSettings& s) { configure(c, s); }

  /// kInvalidArgument (nothing changed) for fractions outside (0, 1], a bad period or a robot
  /// model validate() refuses. Resets the state to rest.
  Status configure(const ProbeControllerSettings<Scalar>& arm, const JointShaperSettings& s) {
    const RobotModel& m = arm.robot;
    const Iso& flange_T_probe = arm.flange_T_probe;
    const auto in01 = [](double f) { return std::isfinite(f) && f > 0.0 && f <= 1.0; };
    if (!(in01(s.joint_fraction) && in01(s.cartesian_fraction) && in01(s.cartesian_velocity_fraction) &&
          in01(s.guard.velocity_fraction) && in01(s.sync_fraction) && in01(s.drift_fraction)) ||
        !(std::isfinite(s.period) && s.period > 0.0) || !validate(m).empty() || !flange_T_probe.matrix().allFinite())
      return Status::kInvalidArgument;
    // Reach bound r_i of the tip from joint i's axis, whatever the joint angles: the lengths of
    // the origins beyond it, the flange and the probe (1-norms: |a| + |d| of each DH row).
    double reach[7];
    double tail = double(flange_T_probe.translation().norm()) + m.kinematics.origin[7].p.lpNorm<1>();
    for (int i = 6; i >= 0; --i) {
      reach[i] = tail;
      tail += m.kinematics.origin[i].p.lpNorm<1>();
    }
    double sum_r = 0;
    for (double r : reach) sum_r += r;
    const CartesianLimits& c = m.cartesian;
    const double acc_cart = s.cartesian_fraction * std::fmin(c.max_lin_acc / sum_r, c.max_rot_acc / 7.0);
    const double jerk_cart = s.cartesian_fraction * std::fmin(c.max_lin_jerk / sum_r, c.max_rot_jerk / 7.0);
    // A share of 1 stays kLimitMargin below the limit, where libfranka's own limiter keeps its
    // bounds (rate_limiting.h, kLimitEps): at the limit itself it would change the command
    // (tests/safety session sweep, joint fraction 1: joint 5 at 15 rad/s^2, limitRate's 14.999).
    const auto share = [](double fraction, double limit) { return std::fmin(fraction * limit, limit - kLimitMargin); };
    for (int i = 0; i < 7; ++i) {
      lim_[i].max_vel = share(s.guard.velocity_fraction, m.qdot_max[i]);
      // The twist line bounds the tip's acceleration itself (twist_line_step), so the joints may
      // use joint_fraction of their own limit to follow it; the joint-space line keeps acc_cart.
      lim_[i].max_acc = share(s.joint_fraction, m.qddot_max[i]);
      line_acc_[i] = std::fmin(lim_[i].max_acc, acc_cart);
      room_(i) = Scalar(s.sync_fraction * lim_[i].max_acc * s.period);
      lim_[i].max_jerk = std::fmin(share(s.joint_fraction, m.qdddot_max[i]), jerk_cart);
      axes_[i].configure(lim_[i], Scalar(s.period));
    }
    lin_acc_ = share(s.cartesian_fraction, c.max_lin_acc);
    rot_acc_ = share(s.cartesian_fraction, c.max_rot_acc);
    model_ = m;
    settings_ = s;
    joint_path_ = arm.path == CommandPath::kJointVelocity;
    kin_ = SerialKinematics<Scalar>(m.kinematics, flange_T_probe);
    reset();
    return Status::kOk;
  }

  /// Back to rest: zero joint velocity and acceleration, zero target.
  void reset() {
    for (auto& a : axes_) a.reset();
    target_twist_.setZero();
    target_qdot_.setZero();
    line_.setZero();
    V_line_.setZero();
    n_line_.setZero();
    drift_ratio_ = -1;
    twist_line_valid_ = false;
    joint_target_ = false;
    has_center_ = false;
    r_line_ = 1;
    sigma_trend_ = SigmaTrend{};
  }

  /// New target: probe-tip velocity in the base frame [v; omega] [m/s; rad/s], e.g.
  /// FrameOutput::tip_twist_base. A non-finite target becomes zero (a smooth stop) and
  /// returns kNonFiniteInput.
  Status set_target_tip_twist(const Vector6& V) {
    joint_target_ = false;
    if (!V.allFinite()) {
      target_twist_.setZero();
      return Status::kNonFiniteInput;
    }
    target_twist_ = V;
    return Status::kOk;
  }

  /// The last tip-twist target [v; omega] in the base frame [m/s; rad/s] (set_target_tip_twist),
  /// before the joint guard; not followed while a joint-space target is set.
  const Vector6& target_tip_twist() const { return target_twist_; }

  /// Where the joint path's null-space term centers the joints [rad] (JointGuardSettings::
  /// nullspace_gain), instead of mid-range, until clear_nullspace_center() or reset().
  void set_nullspace_center(const Vector7& q) {
    center_ = q;
    has_center_ = q.allFinite();
  }
  void clear_nullspace_center() { has_center_ = false; }

  /// New target in joint space [rad/s] (e.g. the return home). Bounded like a twist target.
  Status set_target_qdot(const Vector7& qd) {
    joint_target_ = true;
    if (!qd.allFinite()) {
      target_qdot_.setZero();
      return Status::kNonFiniteInput;
    }
    target_qdot_ = qd;
    return Status::kOk;
  }

  /// One period at the measured joint positions q [rad]. Non-finite q: the joints brake to
  /// rest along their last Jacobian, kNonFiniteInput.
  Status step(const Vector7& q, JointShaperOutput& out) {
    out.guard = JointGuardReport{};
    Status st = Status::kOk;
    bool on_line = false;  // line_ already set from the twist line below
    Vector7 qd_target = Vector7::Zero();
    if (q.allFinite()) {
      Iso T;
      kin_.jacobian(q, J_, T);
      Vector7 lo, hi;
      joint_velocity_bounds(model_, settings_.guard, q, lo, hi);
      if (joint_target_) {
        const Scalar s = scale_into_bounds<Scalar>(target_qdot_, Vector7::Zero(), lo, hi);
        qd_target = s * target_qdot_;
        out.guard.scale = double(s);
        out.guard.velocity_bound = s < Scalar(1);
        twist_line_valid_ = false;
      } else {
        Vector6 V = target_twist_;
        limit_cartesian_velocity(V);
        Vector6 V_out;
        st = guard_tip_twist(model_, settings_.guard, J_, q, V, joint_path_, qd_target, V_out, out.guard,
                             sigma_trend_.rising(), Vector6::Zero().eval(), has_center_ ? &center_ : nullptr);
        on_line = out.guard.sigma_min > settings_.guard.singular_stop && V_out.allFinite();
        if (on_line) on_line = twist_line_step(V_out, qd_target, out.guard, lo, hi);
        if (!on_line) twist_line_valid_ = false;
        sigma_trend_.push(out.guard.sigma_min);
      }
      // The joint-space line is clamped into the bounds; the twist line is already inside them
      // but while it brakes as one (brake_share), and clamping a joint would bend its twist.
      if (!on_line) {
        joint_line_step(qd_target);
        line_ = line_.cwiseMax(lo).cwiseMin(hi);
      }
    } else {
      st = Status::kNonFiniteInput;
      twist_line_valid_ = false;
      joint_line_step(qd_target);
    }
    Vector7 v;
    for (int i = 0; i < 7; ++i) {
      Scalar vi;
      axes_[i].step(line_(i), vi);
      v(i) = vi;
    }
    out.qdot = v.template cast<double>();
    out.tip_twist_base = (J_ * v).template cast<double>();
    out.status = st;
    return st;
  }

  /// Joint velocity of the stream [rad/s].
  Vector7 velocity() const {
    Vector7 v;
    for (int i = 0; i < 7; ++i) v(i) = axes_[i].velocity();
    return v;
  }
  /// The per-joint limits in use [rad/s, rad/s^2, rad/s^3].
  const AxisLimits& joint_limits(int i) const { return lim_[i]; }
  const RobotModel& model() const { return model_; }
  const JointShaperSettings& settings() const { return settings_; }

 private:
  /// The synchronised joint target line_ one period closer to qd_target along a straight line
  /// in joint-velocity space, no joint faster than sync_fraction of its acceleration limit.
  void joint_line_step(const Vector7& qd_target) {
    using std::abs;
    const Vector7 e = qd_target - line_;
    Scalar f = 1;
    for (int i = 0; i < 7; ++i) {
      const Scalar room = Scalar(settings_.sync_fraction * line_acc_[i] * settings_.period);
      if (abs(e(i)) * f > room) f = room / abs(e(i));
    }
    line_ += f * e;
  }

  /// The twist line: V_line moves toward the guard's twist along a straight line in twist space,
  /// as fast as every joint can follow at sync_fraction of its acceleration limit; the joint
  /// target is r J^+(q) V_line plus the guard's null-space term at the measured q, so the tip
  /// twist J q_dot stays on the line even while J changes under a lagging target. r is the
  /// guard's slowdown near a singularity (singular_factor, <= 1), applied to the output each
  /// period and not stored in the line, so the joints near a singularity are as slow as the
  /// guard makes them; it follows the guard's factor no faster than the joints' room allows.
  /// False (nothing changed) when J J^T cannot be inverted.
  bool twist_line_step(const Vector6& V_out, const Vector7& qd_guard, const JointGuardReport& rep, const Vector7& lo,
                       const Vector7& hi) {
    using std::abs;
    const Eigen::Matrix<Scalar, 6, 6> A = J_.lazyProduct(J_.transpose());
    const Eigen::LDLT<Eigen::Matrix<Scalar, 6, 6>> ldlt(A);
    if (ldlt.info() != Eigen::Success) return false;
    const auto pinv = [&](const Vector6& x) -> Vector7 { return J_.transpose() * ldlt.solve(x); };
    const Scalar r_guard =
        Scalar(singular_factor(settings_.guard, rep.sigma_min, sigma_trend_.rising() || rep.sigma_away));
    if (!(r_guard > Scalar(0))) return false;
    const bool held = twist_line_valid_;  // the line was followed last period
    // The slowdown moves the joint image by (r - r_prev) / r_prev of the line: no more per period
    // than every joint's room, so a jump of the factor (sigma_min turning) does not bend the twist.
    Scalar r = r_guard;
    if (held) {
      Scalar c = std::numeric_limits<Scalar>::infinity();
      for (int i = 0; i < 7; ++i)
        if (abs(line_(i)) > Scalar(0))
          c = std::min(c, room_(i) / abs(line_(i)));
      r = std::min(std::max(r_guard, r_line_ * (Scalar(1) - std::min(c, Scalar(1)))), r_line_ * (Scalar(1) + c));
    }
    if (!twist_line_valid_) {  // start from the stream's current tip twist
      V_line_ = (J_ * line_) / r;
      n_line_ = line_ - r * pinv(V_line_);
      drift_ratio_ = -1;
      twist_line_valid_ = true;
    }
    // The guard's null-space term (0 on the Cartesian path): its centering, or the motion that
    // lets the other joints take a held joint's share (saturate_in_null_space), which jumps
    // when a joint is taken in or let go. It moves as one, no joint by more than half the
    // drift's share of its room per period, so the AxisShapers follow it together; what it
    // carries is projected into the null space of each period's J, so that J n = 0 while the
    // probe turns (a term kept from an earlier J moved the tip: FR3, 43 mm/s into the skin).
    const Vector7 n_guard = qd_guard - pinv(V_out);
    {
      n_line_ -= pinv(J_ * n_line_);  // back into the null space of J(q): J changed under it
      const Vector7 dn = n_guard - n_line_;
      Scalar f = 1;
      for (int i = 0; i < 7; ++i) {
        const Scalar step = Scalar(0.5 * settings_.drift_fraction) * room_(i);
        if (abs(dn(i)) * f > step) f = step / abs(dn(i));
      }
      n_line_ += f * dn;
    }
    const Vector7 n = n_line_;
    Vector6 target = V_out / r_guard;          // the guard's twist before its slowdown
    // Drift: what J^+(q), r and n changing under the held line ask of the joints this period.
    Vector7 drift = Vector7::Zero();
    if (held) {
      const Vector7 image = r * pinv(V_line_);
      drift = image + n - line_;
      limit_for_drift(drift, image, r, pinv, target);
    }
    const Vector6 dV = target - V_line_;
    const Vector7 dq = r * pinv(dV);
    Scalar f = 1;
    for (int i = 0; i < 7; ++i) {
      // The line's own step gets the room the drift leaves (at least 1 - drift_fraction of it).
      const Scalar left = std::max(room_(i) - abs(drift(i)), Scalar(1.0 - settings_.drift_fraction) * room_(i));
      if (abs(dq(i)) * f > left) f = left / abs(dq(i));
    }
    // The tip's own acceleration limits, on the line's step.
    const Scalar T = Scalar(settings_.period);
    const Scalar dl = dV.template head<3>().norm(), da = dV.template tail<3>().norm();
    if (dl * f > Scalar(lin_acc_) * T) f = Scalar(lin_acc_) * T / dl;
    if (da * f > Scalar(rot_acc_) * T) f = Scalar(rot_acc_) * T / da;
    V_line_ += f * dV;
    Vector7 task = r * pinv(V_line_);
    // Bounds tightened under the line (a joint braking toward its soft limit): scale the twist,
    // but no faster than every joint can follow together (brake_share).
    const Scalar s = scale_into_bounds<Scalar>(task, n.cwiseMax(lo).cwiseMin(hi), lo, hi);
    if (s < Scalar(1)) {
      const Scalar k = brake_share(s, task, n);
      V_line_ *= k;
      task *= k;
    }
    const Vector7 next = task + n;
    if (!(next.allFinite() && V_line_.allFinite())) return false;
    line_ = next;
    r_line_ = r;
    return true;
  }

  /// Near a singularity J^+(q) turns fast and the joint image of a constant twist moves faster
  /// than the joints may accelerate: they lag the line, and J q_dot leaves it (tests/safety
  /// sweep, FR3 joint path near the wrist: the tip at 0.16 m/s into the skin while the law
  /// asked 4 mm/s, 17.9 N against the 10 N cap). The drift grows as the square of the speed,
  /// so when it passes drift_fraction of a joint's room the target is scaled to
  /// sqrt(drift_fraction / ratio) of the line's current speed (in joint-image terms).
  template <class Pinv>
  void limit_for_drift(const Vector7& drift, const Vector7& image, Scalar r, const Pinv& pinv, Vector6& target) {
    using std::abs;
    using std::sqrt;
    Scalar now = 0;
    for (int i = 0; i < 7; ++i) now = std::max(now, abs(drift(i)) / room_(i));
    // The drift grows as the arm nears a singularity, and the line needs time to slow (it gives
    // up at most 1 - drift_fraction of the joints' room per period): judged by the ratio it
    // will have kDriftLookahead from now at its present rate of growth, the line starts slowing
    // before the joints fall behind it (tests/safety sweep, FR3 joint path, run 85: the ratio
    // grew from 0.5 to 2.2 in 0.26 s and the tip went 0.12 m/s into the skin beyond the command).
    const Scalar growth = drift_ratio_ >= Scalar(0) ? std::max(Scalar(0), now - drift_ratio_) : Scalar(0);
    drift_ratio_ = now;
    const Scalar ratio = now + growth * Scalar(kDriftLookahead / settings_.period);
    const Scalar share = Scalar(settings_.drift_fraction);
    if (!(ratio > share)) return;
    const Scalar speed = image.cwiseAbs().maxCoeff(), want = (r * pinv(target)).cwiseAbs().maxCoeff();
    const Scalar allowed = sqrt(share / ratio) * speed;
    if (want > allowed && want > Scalar(0)) target *= allowed / want;
  }


  /// The share k in [s, 1] of the line to keep this period: the smallest with |k task_i + n_i -
  /// line_i| <= room_i for every joint, so the whole line slows as one and the
  /// tip twist keeps its direction. A cut to s at once (a joint at its soft limit
  /// that the twist turns outward, whose bound is 0 there) left each joint's AxisShaper braking on
  /// its own, and the tip translated into the skin while the probe turned (tests/safety sweep,
  /// FR3: 13.8 N against the 10 N cap). The joint at the limit moves on meanwhile by at most
  /// |task_i| times the braking time, well inside limit_margin. When no k keeps every joint in
  /// its room, the largest lower bound (the hardest cut any joint allows).
  Scalar brake_share(Scalar s, const Vector7& task, const Vector7& n) const {
    using std::abs;
    Scalar k_lo = s;
    for (int i = 0; i < 7; ++i) {
      if (!(abs(task(i)) > Scalar(0))) continue;
      const Scalar b = n(i) - line_(i);
      const Scalar k1 = (-room_(i) - b) / task(i), k2 = (room_(i) - b) / task(i);
      k_lo = std::max(k_lo, std::min(k1, k2));
    }
    return std::min(k_lo, Scalar(1));
  }

  void limit_cartesian_velocity(Vector6& V) const {
    const Scalar f = Scalar(settings_.cartesian_velocity_fraction);
    auto lin = V.template head<3>();
    auto ang = V.template tail<3>();
    const double lin_max = model_.cartesian.max_lin_vel, rot_max = model_.cartesian.max_rot_vel;
    saturate_norm(lin, Scalar(std::fmin(double(f) * lin_max, lin_max - kLimitMargin)));
    saturate_norm(ang, Scalar(std::fmin(double(f) * rot_max, rot_max - kLimitMargin)));
  }

  RobotModel model_{};
  bool joint_path_ = false;
  JointShaperSettings settings_{};
  SerialKinematics<Scalar> kin_{};
  static constexpr double kLimitMargin = 1e-3;  // libfranka's kLimitEps [limit's unit]
  AxisLimits lim_[7];
  double line_acc_[7] = {};        // joint-space line: acc_cart-bounded [rad/s^2]
  Vector7 room_ = Vector7::Zero();  // twist line: sync_fraction max_acc T, per joint [rad/s]
  double lin_acc_ = 0, rot_acc_ = 0;  // twist line: the tip's [m/s^2], [rad/s^2]
  AxisShaper<Scalar> axes_[7];
  Eigen::Matrix<Scalar, 6, 7> J_ = Eigen::Matrix<Scalar, 6, 7>::Zero();
  Vector6 target_twist_ = Vector6::Zero();
  Vector7 target_qdot_ = Vector7::Zero();
  Vector7 line_ = Vector7::Zero();    // the synchronised joint target [rad/s]
  Vector6 V_line_ = Vector6::Zero();  // the twist line [m/s; rad/s]
  Vector7 n_line_ = Vector7::Zero();  // the null-space term the line carries [rad/s]
  static constexpr double kDriftLookahead = 0.2;  // [s] (limit_for_drift)
  Scalar drift_ratio_ = -1;                       // the last period's drift ratio (-1: none)
  bool twist_line_valid_ = false;
  bool joint_target_ = false;
  Vector7 center_ = Vector7::Zero();  // the null-space term's center (has_center_) [rad]
  bool has_center_ = false;
  Scalar r_line_ = 1;          // the slowdown the line's joint image carries
  SigmaTrend sigma_trend_{};   // sigma_min over the periods (singular_factor)
};

}  // namespace asee
