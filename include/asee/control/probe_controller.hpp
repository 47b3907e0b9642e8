// SPDX-License-Identifier: MIT
// One control cycle of A-SEE 2.0 (paper Sec. II-C to II-E): moving average of the normal,
// PD orientation law (eq. (2)), two-stage force law (eqs. (3)-(4)), joystick teleop, safety
// limits, body twist (eq. (7)) to space twist (eq. (6)) to joint velocities (eq. (5)).
// Fixed-size Eigen types only: update() makes no heap allocation.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "asee/control/controller_settings.hpp"
#include "asee/control/force_law.hpp"
#include "asee/control/force_tare.hpp"
#include "asee/control/joint_guard.hpp"
#include "asee/control/moving_average.hpp"
#include "asee/control/orientation_law.hpp"
#include "asee/robot/serial_kinematics.hpp"
#include "asee/control/safety.hpp"
#include "asee/control/teleop.hpp"
#include "asee/control/twist.hpp"
#include "asee/core/status.hpp"
#include "asee/robot/robot_model.hpp"

namespace asee {

/// Inputs of one control cycle. Frames: `probe` = probe tip, z along the probe axis into the
/// body; `base` = robot base. Times are on one clock [s].
template <class Scalar>
struct ControlInput {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  /// Skin normal in the probe frame (eq. (1) sign rule: z >= 0), any length > 0.
  Vector3 normal_probe = Vector3(0, 0, 1);
  /// False when perception produced no normal this frame. A zero or non-finite normal_probe
  /// counts as invalid whatever this says.
  bool normal_valid = false;
  /// Time the normal was measured [s]; a normal is used once (only if newer than the last).
  Scalar normal_time = std::numeric_limits<Scalar>::quiet_NaN();
  /// True when the caller smoothed the normal itself and expressed it in this cycle's probe
  /// frame (ScanSession averages in the base frame, so the mean follows the probe as it turns):
  /// normal_probe is then used as the mean, not pushed into the moving average, and normal_time
  /// (the newest capture in the mean) only feeds the watchdog.
  bool normal_smoothed = false;
  /// The normal's stated uncertainty, 1 sigma RMS angle [rad] (NormalEstimate::sigma_deg); 0:
  /// none stated. The tilt slows above orientation/sigma_slow and holds from sigma_hold.
  Scalar normal_sigma = 0;
  /// Measured contact force F_z along probe z [N], > 0 when pressing into the body, as the
  /// sensor reads it: the controller subtracts its own tare (ForceTareSettings).
  Scalar force_z = std::numeric_limits<Scalar>::quiet_NaN();
  /// Time of the force reading [s].
  Scalar force_time = std::numeric_limits<Scalar>::quiet_NaN();
  /// The skin's depth in camera 1 [m]: eq. (4)'s min(d_z), taken as a low quantile of the
  /// processed cloud's z (PerceptionResult::near_dz); NaN when unavailable.
  Scalar near_dz = std::numeric_limits<Scalar>::quiet_NaN();
  /// Joystick axes in [-1, 1]: x, y slide and twist about probe z.
  JoystickAxes<Scalar> joystick{};
  /// Current time [s].
  Scalar now = 0;
  /// Control interval since the previous update [s], > 0.
  Scalar dt = 0;
  /// Joint positions [rad].
  Vector7 q = Vector7::Zero();
};

/// What happened in a cycle; several can be set at once.
struct ControlFlags {
  bool watchdog = false;       ///< no valid normal within normal_timeout: omega_x = omega_y = 0
  bool force_stale = false;    ///< force reading stale or non-finite: v_z = 0
  bool force_cap = false;      ///< force above the cap: retract along -z, orientation paused
  bool saturated = false;      ///< a rate, speed or joint-speed limit scaled the command
  bool near_singular = false;  ///< sigma_min below the guard's threshold: the command slowed (or stopped)
  bool joint_limit = false;    ///< a joint at its soft limit stopped the task part of the command
  /// A joint braking toward its soft limit slowed the command (status kJointLimit: the arm
  /// does not do what the laws ask, so the status says which limit holds it back).
  bool joint_braking = false;
  bool invalid_input = false;  ///< a non-finite or out-of-domain input zeroed (part of) the command
  bool tare_rejected = false;  ///< the in-air force readings' median exceeded force_tare.max_offset: no tare
  /// The newest normal's uncertainty slowed the tilt (above sigma_slow) or held it (from
  /// sigma_hold: omega_x = omega_y = 0, status kUncertain).
  bool uncertain = false;
  bool uncertain_hold = false;
};

/// Outputs of one control cycle. Twists are linear first, [v; omega] ([m/s; rad/s]).
template <class Scalar>
struct ControlOutput {
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  /// Body twist of eq. (7) in the probe frame: [v_tx, v_ty, v_tz, omega_nx, omega_ny, omega_nz].
  Vector6 twist_body = Vector6::Zero();
  /// Space twist of eq. (6) in the base frame (v = velocity of the point at the base origin).
  Vector6 twist_space = Vector6::Zero();
  /// Probe-tip velocity in the base frame [p_dot; omega] (libfranka O_dP_EE with EE = tip),
  /// bounded so that every joint stays inside its limits on settings.path: through the robot's
  /// own undamped inverse (Cartesian path), or through the joint path's guard.
  Vector6 tip_twist_base = Vector6::Zero();
  /// Joint velocities of eq. (5) [rad/s]: the joint path's guard applied to the twist (the
  /// undamped inverse, its null-space joint centering, or a joint held at its bound while the
  /// others carry the task).
  Vector7 qdot = Vector7::Zero();
  /// base_T_probe at the input q.
  Eigen::Transform<Scalar, 3, Eigen::Isometry> base_T_probe = Eigen::Transform<Scalar, 3, Eigen::Isometry>::Identity();
  /// Stage of the force law, eq. (4).
  ContactStage stage = ContactStage::kLanding;
  ControlFlags flags{};
  /// Smallest singular value of the tip Jacobian [m/rad] (0 when not computed).
  Scalar sigma_min = 0;
  /// The force sensor's zero offset subtracted from force_z (the tare) [N].
  Scalar force_offset = 0;
  /// The contact force the cap judges [N]: the tared F_z over cos of the probe's tilt to the
  /// smoothed normal (safety.hpp, force_cap), NaN when the reading is stale.
  Scalar force_normal = std::numeric_limits<Scalar>::quiet_NaN();
};

/// Per-cycle composition: call update() once per control cycle (the perception rate,
/// 30-90 Hz), then feed tip_twist_base (or qdot) to a 1 kHz JointSpaceShaper.
///
/// Every output is the command to send, whatever the status (see status.hpp): components
/// whose inputs were invalid are zero, and an invalid now/dt/q zeroes everything. The
/// returned Status is the most severe condition:
/// kInvalidArgument / kNonFiniteInput (now, dt or q: all zero) > kForceCapExceeded >
/// kForceStale > kNonFiniteInput (joystick, or near_dz while landing) > kJointLimit >
/// kWatchdogTimeout > kUncertain (the tilt held for the normal's uncertainty) > kNearSingular >
/// kOk; `flags` tell every condition of the cycle.
template <class Scalar>
class ProbeController {
 public:
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Vector6 = Eigen::Matrix<Scalar, 6, 1>;
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  using Input = ControlInput<Scalar>;
  using Output = ControlOutput<Scalar>;
  using Settings = ProbeControllerSettings<Scalar>;

  explicit ProbeController(const Settings& s = Settings()) { configure(s); }

  /// Applies settings and resets the state. kInvalidArgument, with the settings unchanged,
  /// when validate() rejects them (its message says why).
  Status configure(const Settings& s) {
    if (!validate(s).empty()) return Status::kInvalidArgument;
    settings_ = s;
    orientation_ = OrientationLaw<Scalar>(s.orientation);
    force_ = ForceLaw<Scalar>(s.force);
    tare_ = ForceTare<Scalar>(s.force_tare);
    kin_ = SerialKinematics<Scalar>(s.robot.kinematics, s.flange_T_probe);
    const Status st = average_.configure(s.moving_average);
    reset();
    return st;
  }

  /// Forgets all history (moving average, derivative memory, force smoothing, stage, tare).
  void reset() {
    average_.reset();
    orientation_.reset();
    force_.reset();
    tare_.reset();
    last_normal_time_ = std::numeric_limits<Scalar>::quiet_NaN();
    sigma_trend_ = SigmaTrend{};
    cos_tilt_ = 1;
    normal_sigma_ = 0;
  }

  /// One control cycle: `in` as documented on ControlInput; writes every field of `out`
  /// (twists linear first [v; omega]: body in the probe frame, space and tip in the base
  /// frame; qdot [rad/s]). Returns the most severe condition (see the class comment).
  Status update(const Input& in, Output& out) {
    using std::isfinite;
    out = Output();
    // --- cycle inputs: time, interval, joints -------------------------------------------
    if (!(isfinite(in.now) && isfinite(in.dt)) || !in.q.allFinite()) return fail(out, Status::kNonFiniteInput);
    if (!(in.dt > Scalar(0))) return fail(out, Status::kInvalidArgument);
    const SafetySettings& sf = settings_.safety;
    Status st_input = Status::kOk;

    // --- normal: moving average of new valid normals (Sec. II-C), watchdog ---------------
    // A remembered stamp in the future of `now` means the clock stepped back (or one frame
    // carried a bad stamp): forget it, else every later normal would be rejected as "older"
    // until the clock caught up again.
    if (last_normal_time_ > in.now) last_normal_time_ = std::numeric_limits<Scalar>::quiet_NaN();
    // Only a finite normal of non-zero length counts, whatever normal_valid says: a zero vector
    // is not stored by the average and must not feed the watchdog either.
    const bool normal_usable = in.normal_valid && in.normal_probe.allFinite() && in.normal_probe.norm() > Scalar(1e-6);
    const bool stamp_ok = isfinite(in.normal_time) && in.normal_time <= in.now;
    if (in.normal_smoothed) {
      // The caller's mean replaces ours; a mean whose newest capture is older than ours is kept
      // out of the watchdog's clock only.
      average_.reset();
      Vector3 unused;
      if (normal_usable && stamp_ok) {
        average_.push(in.normal_probe, unused);
        normal_sigma_ = in.normal_sigma;
        if (!(in.normal_time <= last_normal_time_)) last_normal_time_ = in.normal_time;
      }
    } else if (normal_usable && stamp_ok && !(in.normal_time <= last_normal_time_)) {  // newer (or the first)
      Vector3 filtered;
      const Status s = average_.push(in.normal_probe, filtered);
      // kDegenerate here means the sample was stored but the mean has no direction.
      if (s == Status::kOk || s == Status::kDegenerate) {
        last_normal_time_ = in.normal_time;
        normal_sigma_ = in.normal_sigma;
      }
    }
    Vector2 omega_xy = Vector2::Zero();
    const bool normal_fresh = is_fresh(last_normal_time_, in.now, Scalar(sf.normal_timeout));
    if (!normal_fresh) {
      out.flags.watchdog = true;
      average_.reset();
      orientation_.reset();
    } else {
      Vector3 n;
      bool sat = false;
      if (average_.value(n) == Status::kOk) {
        cos_tilt_ = n.z() / n.norm();
        if (orientation_.update(n, in.dt, omega_xy, &sat) != Status::kOk) omega_xy.setZero();  // eq. (2)
        // The tilt slows as the newest normal's uncertainty grows and holds past sigma_hold.
        const double share = uncertainty_share(static_cast<double>(normal_sigma_), settings_.orientation);
        out.flags.uncertain = share < 1.0;
        out.flags.uncertain_hold = share <= 0.0;
        omega_xy *= Scalar(share);
      } else {
        orientation_.reset();
      }
      out.flags.saturated |= sat;
    }

    // --- force: tare, staleness, cap, two-stage law (eqs. (3)-(4)) ----------------------
    Scalar v_z = 0;
    const bool force_ok = isfinite(in.force_z) && is_fresh(in.force_time, in.now, Scalar(sf.force_timeout));
    {
      // In the air: still landing and the skin seen farther than d~ (eq. (4)), so the true force
      // is 0. Contact (scanning, or the skin within d~) freezes the tare; with no skin in view
      // (near_dz NaN) the reading is neither.
      const Scalar d = Scalar(settings_.force.d_threshold);
      const bool landing = force_.stage() == ContactStage::kLanding;
      if (!landing || (isfinite(in.near_dz) && in.near_dz <= d)) {
        tare_.freeze();
      } else if (force_ok && isfinite(in.near_dz)) {
        tare_.push_in_air(in.force_z);
      }
    }
    out.force_offset = tare_.offset();
    out.flags.tare_rejected = tare_.rejected();
    const Scalar force_z = in.force_z - tare_.offset();
    // The cap judges the force along the skin's normal, with the last smoothed normal's tilt.
    if (force_ok) out.force_normal = contact_force_along_normal(force_z, cos_tilt_);
    if (!force_ok) {
      out.flags.force_stale = true;
      force_.set_previous(Scalar(0));
    } else if (out.force_normal > Scalar(sf.force_cap)) {
      out.flags.force_cap = true;
      v_z = -Scalar(sf.retract_speed);  // retract along -z
      omega_xy.setZero();               // orientation control pauses
      orientation_.reset();
      force_.set_previous(v_z);
    } else if (force_.update(in.near_dz, force_z, v_z) != Status::kOk) {
      v_z = 0;
      out.flags.invalid_input = true;
      st_input = Status::kNonFiniteInput;
    }
    out.stage = force_.stage();

    // --- teleop (Sec. II-E) ------------------------------------------------------------
    Vector3 joy = Vector3::Zero();
    const bool teleop_on = !out.flags.force_cap &&
                           (!settings_.teleop_only_when_scanning || out.stage == ContactStage::kScanning);
    if (teleop_on && joystick_to_velocity(in.joystick, settings_.teleop, joy) != Status::kOk) {
      joy.setZero();
      out.flags.invalid_input = true;
      st_input = Status::kNonFiniteInput;
    }

    // --- body twist, eq. (7), and speed limits -----------------------------------------
    Vector6 body = compose_body_twist<Scalar>(joy, v_z, omega_xy);
    out.flags.saturated |= limit_twist(body, sf);

    // --- kinematics: eq. (6) to the tip twist, eq. (5) undamped, as the robot inverts it ----
    Eigen::Matrix<Scalar, 6, 7> J;
    kin_.jacobian(in.q, J, out.base_T_probe);
    const Vector6 tip = body_to_tip_base(out.base_T_probe, body);
    Vector7 qdot_cart, qdot_joint;
    Vector6 tip_cart, tip_joint;
    JointGuardReport rc, rj;
    const RobotModel& rm = settings_.robot;
    // The force law's v_z keeps what the bounds leave when a turn scales the twist (V_keep).
    const Vector6 tip_z =
        body_to_tip_base(out.base_T_probe, compose_body_twist<Scalar>(Vector3::Zero(), body(2), Vector2::Zero()));
    const Status gc = guard_tip_twist(rm, settings_.joint_guard, J, in.q, tip, false, qdot_cart, tip_cart, rc,
                                      sigma_trend_.rising(), tip_z);
    const Status gj = guard_tip_twist(rm, settings_.joint_guard, J, in.q, tip, true, qdot_joint, tip_joint, rj,
                                      sigma_trend_.rising(), tip_z);
    sigma_trend_.push(rc.sigma_min);  // singular_factor: for the next frame
    if (gc == Status::kNonFiniteInput || gj == Status::kNonFiniteInput) return fail(out, Status::kDegenerate);
    // The twists carry the factors of the path the command feeds: the robot's own inverse has
    // no null space to lean on; the joint path's may hold a joint and go on. qdot is the joint
    // path's.
    const bool joint_path = settings_.path == CommandPath::kJointVelocity;
    const JointGuardReport& rp = joint_path ? rj : rc;
    out.sigma_min = Scalar(rc.sigma_min);
    out.flags.near_singular = rp.near_singular;
    out.flags.joint_limit = rp.joint_limit;
    out.flags.joint_braking = rp.joint_braking;
    out.flags.saturated |= rp.scale < 1.0;
    const Scalar v_z_kept = body(2) * Scalar(rp.scale_keep);
    body *= Scalar(rp.scale);
    body(2) = v_z_kept;
    const Vector6 space = body_to_space(out.base_T_probe, body);  // eq. (6)
    if (!(body.allFinite() && space.allFinite() && qdot_joint.allFinite() && tip_cart.allFinite() && tip_joint.allFinite()))
      return fail(out, Status::kDegenerate);
    out.twist_body = body;
    out.twist_space = space;
    out.tip_twist_base = joint_path ? tip_joint : tip_cart;
    out.qdot = qdot_joint;

    if (out.flags.force_cap) return Status::kForceCapExceeded;
    if (out.flags.force_stale) return Status::kForceStale;
    if (st_input != Status::kOk) return st_input;
    if (out.flags.joint_limit || out.flags.joint_braking) return Status::kJointLimit;
    if (out.flags.watchdog) return Status::kWatchdogTimeout;
    if (out.flags.uncertain_hold) return Status::kUncertain;
    if (out.flags.near_singular) return Status::kNearSingular;
    return Status::kOk;
  }

  const Settings& settings() const { return settings_; }
  const SerialKinematics<Scalar>& kinematics() const { return kin_; }
  ContactStage stage() const { return force_.stage(); }

 private:
  Status fail(Output& out, Status s) {
    const ControlFlags keep = out.flags;
    out = Output();
    out.flags = keep;
    out.flags.invalid_input = true;
    out.stage = force_.stage();
    out.force_offset = tare_.offset();
    orientation_.reset();
    force_.set_previous(Scalar(0));
    return s;
  }

  Settings settings_{};
  NormalMovingAverage<Scalar> average_{};
  OrientationLaw<Scalar> orientation_{};
  ForceLaw<Scalar> force_{};
  ForceTare<Scalar> tare_{};
  SerialKinematics<Scalar> kin_{};
  Scalar last_normal_time_ = std::numeric_limits<Scalar>::quiet_NaN();
  Scalar cos_tilt_ = 1;        // cos of the probe's tilt to the last smoothed normal [-]
  Scalar normal_sigma_ = 0;    // the newest normal's stated uncertainty [rad]
  SigmaTrend sigma_trend_{};   // sigma_min over the frames (singular_factor)
};

}  // namespace asee
