// SPDX-License-Identifier: MIT
// The whole scan of Sec. II-E (Fig. 3) as one 1 kHz tick: home -> landing -> scanning (eqs.
// 2-7) -> leaving the skin -> return to the start pose, with a supervisor that holds every
// period, not only on camera frames. Each tick takes the joints and their stamp, the force along
// the probe, the operator's requests and the newest perception result from a wait-free mailbox
// (perception_mailbox.hpp, filled by the perception thread), and returns the command of the
// chosen interface through a JointSpaceShaper. On each new frame (or every stale_after without
// one) the control laws run once (ProbeController); between frames the supervisor
//   - caps the force on every tick: above the controller's cap the probe retracts along its axis
//     within the same tick, at least at retract_floor; above hard_cap_factor x the cap, a fault;
//   - keeps the normal in the base frame at its capture time (PoseHistory) and expresses the
//     moving average of eq. (1)'s normals in the probe frame of every tick: the tilt command
//     only turns the probe toward that normal, never faster than K_p of eq. (2) times the error
//     left, so a late or stale normal never turns the probe past it;
//   - holds the tilt and stops teleop after perception_hold without a normal, and faults after
//     perception_lost; faults on stale or frozen joints, a lost force reading, or the tip leaving
//     its travel box. Each fault has a cause (FaultCause) and its own safe motion (off the skin,
//     or braking to rest), and ends only on the operator's reset_fault.
// The finish request first retracts (along the measured skin normal, so that a probe still
// tilted does not slide along the skin; along its axis without one) until the force has stayed
// below the contact force over leave_clearance, with the cap live, then returns to where the scan
// started: on both paths by aiming the tip at its start pose (on the joint path the joints may
// end elsewhere on their self-motion: the shaper's null-space centering moves them, not the tip).
// A retraction or return the joint guard holds without progress for stall_time is a fault
// (kStalled): a joint at its soft limit or a singularity leaves no way that is safe (but a
// retraction of a probe that has not touched the skin since the start: it returns from there).
// A start is refused, with a message naming the joint, when a joint lies inside
// its soft band (JointGuardSettings::limit_margin): the session never moves a joint toward a
// limit it is already past; and near a singularity (sigma_min below the guard's threshold),
// where the guard would slow the whole scan to a crawl. Nothing is allocated and no lock is
// taken in tick().
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "asee/control/joint_space_shaper.hpp"
#include "asee/control/moving_average.hpp"
#include "asee/control/probe_controller.hpp"
#include "asee/control/pseudoinverse.hpp"
#include "asee/core/constants.hpp"
#include "asee/core/status.hpp"
#include "asee/pipeline/workflow.hpp"
#include "asee/session/perception_mailbox.hpp"
#include "asee/session/pose_history.hpp"
#include "asee/session/session_settings.hpp"

namespace asee {

enum class SessionState : std::uint8_t {
  kHome = 0,   ///< no motion; waits for `start`
  kLanding,    ///< approaching the body on distance (eq. (4), first case)
  kScanning,   ///< in contact: normal positioning, force control, teleoperation (eqs. 2-7)
  kLeaving,    ///< after `finish`: retracting along the probe axis until off the skin
  kReturning,  ///< off the skin: back to the start pose
  kFault,      ///< the fault's safe motion, then rest, until `reset_fault`
};

constexpr const char* to_string(SessionState s) {
  switch (s) {
    case SessionState::kHome: return "home";
    case SessionState::kLanding: return "landing";
    case SessionState::kScanning: return "scanning";
    case SessionState::kLeaving: return "leaving";
    case SessionState::kReturning: return "returning";
    case SessionState::kFault: return "fault";
  }
  return "unknown";
}

/// The operator's requests of one tick (one-shot: set them for one tick).
struct SessionRequest {
  bool start = false;        ///< home -> landing (refused inside a joint's soft band)
  bool finish = false;       ///< landing / scanning -> leaving -> returning -> home
  bool reset_fault = false;  ///< fault -> home, once its safe motion is over and the arm is at rest
  bool stop = false;         ///< brake to rest now: a fault (kStopRequested) until reset
};

/// One 1 ms tick's inputs. Times on one clock [s] (the perception stamps too).
struct SessionInput {
  Eigen::Matrix<double, 7, 1> q = Eigen::Matrix<double, 7, 1>::Zero();  ///< measured joints [rad]
  double q_stamp = std::numeric_limits<double>::quiet_NaN();             ///< time of q [s]
  /// Contact force along probe z [N], > 0 pressing into the body, as the sensor (or the robot's
  /// external wrench estimate) reads it; NaN when there is none. The controller tares it.
  double force_z = std::numeric_limits<double>::quiet_NaN();
  double force_stamp = std::numeric_limits<double>::quiet_NaN();  ///< time of force_z [s]
  JoystickAxes<double> joystick{};  ///< x, y slide and twist in [-1, 1]
  SessionRequest request{};
  double now = std::numeric_limits<double>::quiet_NaN();  ///< [s]
};

/// What the tick did; several can hold at once.
struct SessionFlags {
  bool control_step = false;     ///< the control laws ran this tick
  bool new_frame = false;        ///< a perception result was taken from the mailbox
  bool frame_rejected = false;   ///< ... whose capture time could not be used (too old, or no pose then)
  bool force_cap = false;        ///< above the cap: retracting along the probe axis
  bool force_stale = false;      ///< no fresh force reading: no motion along the axis, no teleop
  bool perception_hold = false;  ///< no new normal for perception_hold: tilt held, teleop off
  bool tilt_limited = false;     ///< the tilt command was cut so as not to turn past the normal
  bool start_refused = false;    ///< a start request was refused (ScanSession::refusal() says why)
};

/// One tick's command and what it is. Send qdot (joint velocity path) or tip_twist_base
/// (Cartesian velocity path: O_dP_EE with the probe tip as end effector, base frame, [v; w]).
struct SessionOutput {
  Eigen::Matrix<double, 7, 1> qdot = Eigen::Matrix<double, 7, 1>::Zero();  ///< [rad/s]
  Eigen::Matrix<double, 6, 1> tip_twist_base = Eigen::Matrix<double, 6, 1>::Zero();  ///< [m/s; rad/s]
  SessionState state = SessionState::kHome;
  FaultCause fault = FaultCause::kNone;
  /// The most severe condition: kFault > kNonFiniteInput > kForceCapExceeded > kForceStale >
  /// kJointLimit > kWatchdogTimeout > kNearSingular > the laws' own status > kOk.
  Status status = Status::kOk;
  SessionFlags flags{};
  double force_normal = std::numeric_limits<double>::quiet_NaN();  ///< contact force the cap judges [N]
  double normal_age = std::numeric_limits<double>::infinity();    ///< since the newest normal's capture [s]
  double tilt_error = std::numeric_limits<double>::quiet_NaN();   ///< probe axis to the smoothed normal [rad]
  JointGuardReport guard{};  ///< the stream's joint guard this period
};

class ScanSession {
 public:
  using Vector3 = Eigen::Vector3d;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Vector7 = Eigen::Matrix<double, 7, 1>;

  /// The controller's default arm (the Panda), the library's defaults and an identity probe
  /// mount; configure() sets the rig.
  ScanSession() { configure(ProbeControllerSettings<double>{}, SessionSettings{}); }

  /// The controller's settings (the arm, its limits and the probe mount: set once here; the
  /// shaper takes the same arm and joint guard) and the session's. kInvalidArgument, with
  /// nothing changed, when validate_session() refuses them. Resets to home.
  Status configure(const ProbeControllerSettings<double>& c, const SessionSettings& s) {
    if (!validate_session(s, c).empty()) return Status::kInvalidArgument;
    SessionSettings ss = s;
    ss.shaper.guard = c.joint_guard;
    ProbeControllerSettings<double> cc = c;
    cc.path = s.path;  // the controller bounds the twist for the path the shaper streams
    if (ctrl_.configure(cc) != Status::kOk) return Status::kInvalidArgument;
    if (shaper_.configure(cc, ss.shaper) != Status::kOk) return Status::kInvalidArgument;
    MovingAverageSettings avg = c.moving_average;
    if (average_.configure(avg) != Status::kOk) return Status::kInvalidArgument;
    settings_ = ss;
    reset();
    return Status::kOk;
  }

  /// Home, no fault, the stream at rest, every history forgotten (not the mailbox).
  void reset() {
    ctrl_.reset();
    shaper_.reset();
    average_.reset();
    history_.clear();
    control_ = ControlOutput<double>{};
    state_ = SessionState::kHome;
    fault_ = FaultCause::kNone;
    fault_motion_ = FaultMotion::kNone;
    last_control_ = last_normal_stamp_ = force_missing_since_ = nan();
    normal_sigma_ = 0;
    frame_near_dz_ = nan();
    frame_pending_ = cap_latched_ = false;
    have_prev_q_ = false;
    frozen_travel_ = 0;
    stall_since_ = nan();
    touched_ = false;
    refusal_[0] = '\0';
  }

  /// The perception thread publishes here (PerceptionMailbox::publish); tick() reads it.
  PerceptionMailbox& mailbox() { return mailbox_; }

  /// One 1 ms period. Writes every field of `out`; the command is always the one to send.
  Status tick(const SessionInput& in, SessionOutput& out) {
    out = SessionOutput{};
    const double now = in.now;
    const bool q_ok = in.q.allFinite() && std::isfinite(now);
    const bool q_fresh = q_ok && is_fresh(in.q_stamp, now + 1e-9, settings_.q_timeout + 1e-9);

    // --- the robot's state: finite, fresh, moving when the stream moves it -----------------
    if (q_ok) {
      const bool same = have_prev_q_ && (in.q.array() == prev_q_.array()).all();
      frozen_travel_ = same ? frozen_travel_ + shaper_.velocity().cwiseAbs().maxCoeff() * settings_.shaper.period : 0.0;
      prev_q_ = in.q;
      have_prev_q_ = true;
      ctrl_.kinematics().forward(in.q, T_);
      history_.push(std::isfinite(in.q_stamp) ? in.q_stamp : now, T_.linear());
    }
    if (active()) {
      if (!q_ok) {
        enter_fault(FaultCause::kInvalidRobotState);
      } else if (!q_fresh) {
        enter_fault(FaultCause::kRobotStateStale);
      } else if (frozen_travel_ > settings_.q_frozen_motion) {
        enter_fault(FaultCause::kRobotStateFrozen);
      }
    } else if (state_ == SessionState::kFault && !q_ok) {
      fault_motion_ = FaultMotion::kBrake;  // nothing to steer by
    }

    // --- perception: the newest frame's normal into the base frame at its capture time ------
    if (mailbox_.read(snapshot_)) {
      out.flags.new_frame = true;
      out.flags.frame_rejected = !take_frame(now);
    }

    // --- force: fresh, tared, judged along the normal (as the controller's cap) -------------
    const bool force_fresh = std::isfinite(in.force_z) && is_fresh(in.force_stamp, now, settings_.force_timeout);
    if (force_fresh) {
      force_missing_since_ = nan();
    } else if (!std::isfinite(force_missing_since_)) {
      force_missing_since_ = now;
    }
    Vector3 n_probe = Vector3::UnitZ();
    const bool have_normal = q_ok && normal_in_probe(n_probe);
    const double F = force_fresh ? contact_force_along_normal(in.force_z - control_.force_offset,
                                                              have_normal ? n_probe.z() : 1.0)
                                 : nan();
    out.force_normal = F;
    out.flags.force_stale = !force_fresh;
    if (have_normal) out.tilt_error = std::atan2(n_probe.head<2>().norm(), n_probe.z());
    const SafetySettings& sf = ctrl_.settings().safety;
    const double contact = ctrl_.settings().force.contact_force;
    // On the skin: kTouchTicks fresh readings in a row at or above the contact force, so that a
    // noisy reading in the air neither holds a retraction on nor counts as touching again (a
    // stale tick neither adds nor clears).
    if (force_fresh) touch_ticks_ = F >= contact ? std::min(touch_ticks_ + 1, kTouchTicks) : 0;
    const bool touching = touch_ticks_ >= kTouchTicks;
    if (touching && state_ != SessionState::kHome) touched_ = true;

    // --- requests ---------------------------------------------------------------------------
    if (in.request.stop && state_ != SessionState::kFault) enter_fault(FaultCause::kStopRequested);
    switch (state_) {
      case SessionState::kHome:
        if (in.request.start) try_start(in, q_fresh, out);
        break;
      case SessionState::kLanding:
      case SessionState::kScanning:
        if (in.request.finish) begin_leaving();
        break;
      case SessionState::kFault:
        if (in.request.reset_fault && fault_motion_done() && q_fresh && shaper_.velocity().isZero(0.0)) {
          reset_to_home();
        }
        break;
      default: break;
    }

    // --- supervisor: the checks of every moving state ---------------------------------------
    if (active()) {
      if (!force_fresh && now - force_missing_since_ > settings_.force_lost) {
        enter_fault(FaultCause::kForceLost);
      } else if (force_fresh && F > settings_.hard_cap_factor * sf.force_cap) {
        enter_fault(FaultCause::kForceHardLimit);
      } else if ((T_.translation() - start_tip_).cwiseAbs().maxCoeff() > settings_.travel_box) {
        enter_fault(FaultCause::kTravelLimit);
      }
    }
    if (in_task()) {
      out.normal_age = now - (std::isfinite(last_normal_stamp_) ? std::max(last_normal_stamp_, start_time_) : start_time_);
      if (out.normal_age > settings_.perception_lost) enter_fault(FaultCause::kPerceptionLost);
    }

    // --- the laws: once per frame, or every stale_after without one --------------------------
    if (in_task() && (frame_pending_ || !(now - last_control_ < settings_.stale_after))) {
      control_step(in, n_probe, have_normal);
      out.flags.control_step = true;
    }

    // --- this tick's target -----------------------------------------------------------------
    shaper_.clear_nullspace_center();  // mid-range, but on the return (return_step)
    const double v_retract = retract_speed(F);
    switch (state_) {
      case SessionState::kLanding:
      case SessionState::kScanning: {
        Vector6 b = control_.twist_body;
        if (out.normal_age > settings_.perception_hold) {
          b(0) = b(1) = 0;
          b.tail<3>().setZero();
          out.flags.perception_hold = true;
        } else if (have_normal) {
          out.flags.tilt_limited = limit_tilt(n_probe, b);
          slide_along_skin(n_probe, b);
        } else {
          b(3) = b(4) = 0;
        }
        if (!force_fresh) b(0) = b(1) = b(2) = b(5) = 0;
        // Above the cap the retraction holds until the laws have seen a reading at or below it.
        if (force_fresh && F > sf.force_cap) cap_latched_ = true;
        if (cap_latched_) {
          // Off the skin as the finish leaves it (retract): where a joint's bound blocks -z, a
          // free direction or no motion, never the push the blocked -z would leave.
          out.flags.force_cap = true;
          retract(in.q, v_retract, true);
          break;
        }
        set_body_target(b);
        break;
      }
      case SessionState::kLeaving:
        if (force_fresh && F > sf.force_cap) out.flags.force_cap = true;
        if (left_skin(touching, settings_.leave_clearance)) {
          state_ = SessionState::kReturning;
          return_step(in.q);
        } else if (retracted_too_far()) {
          enter_fault(FaultCause::kContactPersists);
          brake();
        } else {
          retract(in.q, v_retract, touching);
        }
        break;
      case SessionState::kReturning:
        if (touching) {  // touching again: off the skin first
          // The return's way home keeps meeting the skin: no progress (kStalled) after 3 times.
          if (++touches_ > 3) {
            enter_fault(FaultCause::kStalled);
            brake();
            break;
          }
          state_ = SessionState::kLeaving;
          begin_retraction();
          retract(in.q, v_retract, touching);
        } else if (return_step(in.q)) {
          reset_to_home();
          brake();
        }
        break;
      case SessionState::kFault:
        if (fault_motion_ == FaultMotion::kRetract && q_ok) {
          const double need = force_fresh ? settings_.leave_clearance : 2.0 * settings_.leave_clearance;
          if (left_skin(touching, need) || retracted_too_far()) {
            fault_motion_ = FaultMotion::kDone;
            brake();
          } else {
            retract(in.q, v_retract, false);
          }
        } else if (fault_ == FaultCause::kStalled && q_ok && force_fresh && F > sf.force_cap) {
          // Stalled on the skin: the cap stays live (the guard still stops a push or a joint
          // toward its limit).
          out.flags.force_cap = true;
          retract(in.q, v_retract, false);
        } else {
          brake();
        }
        break;
      case SessionState::kHome: brake(); break;
    }

    // --- the 1 kHz stream ---------------------------------------------------------------------
    JointShaperOutput so;
    const Status sst = shaper_.step(in.q, so);
    // Leaving or returning without progress over stall_time: a fault that says so (the guard's
    // stop stays: the arm brakes to rest).
    if (state_ == SessionState::kLeaving || state_ == SessionState::kReturning) {
      double e = progress_measure();
      if (!(now - stall_since_ < settings_.stall_time)) {  // a new window (or the first)
        if (std::isfinite(stall_since_) && stall_state_ == state_ && stalled(e)) {
          if (state_ == SessionState::kLeaving && !touched_) {
            // Not on the skin since the start: nothing to leave, home from here (a landing the
            // guard held short of the skin near a singularity, whose retraction ran into it:
            // session sweep, Panda Cartesian run 50).
            state_ = SessionState::kReturning;
            e = progress_measure();
          } else {
            enter_fault(FaultCause::kStalled);
          }
        }
        stall_since_ = now;
        stall_ref_ = e;
        stall_tip_ = T_.translation();
        stall_state_ = state_;
      } else if (stall_state_ != state_) {
        stall_since_ = now;
        stall_ref_ = e;
        stall_tip_ = T_.translation();
        stall_state_ = state_;
      }
    } else {
      stall_since_ = nan();
    }
    out.qdot = so.qdot;
    out.tip_twist_base = so.tip_twist_base;
    out.guard = so.guard;
    out.state = state_;
    out.fault = fault_;
    out.status = summarize(out, sst);
    return out.status;
  }

  SessionState state() const { return state_; }
  FaultCause fault() const { return fault_; }
  /// In a fault, its safe motion (off the skin, or braking) is over: reset_fault is taken once
  /// the arm is at rest.
  bool fault_motion_over() const { return state_ == SessionState::kFault && fault_motion_done(); }
  /// Why the last start was refused ("" when none was): names the joint and its soft limit.
  const char* refusal() const { return refusal_.data(); }
  /// The last control step's output (the laws' body twist, stage, flags and status).
  const ControlOutput<double>& last_control() const { return control_; }
  Status last_control_status() const { return control_status_; }
  const ProbeController<double>& controller() const { return ctrl_; }
  const JointSpaceShaper<double>& shaper() const { return shaper_; }
  const SessionSettings& settings() const { return settings_; }
  /// The tip's pose at the start request (the return's goal), base frame.
  const Eigen::Isometry3d& start_pose() const { return start_T_; }
  /// base_T_probe at the last tick's joints (the library's kinematics).
  const Eigen::Isometry3d& pose() const { return T_; }

 private:
  enum class FaultMotion : std::uint8_t { kNone = 0, kBrake, kRetract, kDone };

  static double nan() { return std::numeric_limits<double>::quiet_NaN(); }

  /// Landing or scanning: the laws steer.
  bool in_task() const { return state_ == SessionState::kLanding || state_ == SessionState::kScanning; }
  /// Any state that moves the arm on purpose.
  bool active() const {
    return in_task() || state_ == SessionState::kLeaving || state_ == SessionState::kReturning;
  }

  bool fault_motion_done() const { return fault_motion_ == FaultMotion::kBrake || fault_motion_ == FaultMotion::kDone; }

  void enter_fault(FaultCause c) {
    if (state_ == SessionState::kFault) return;
    const bool moving = active();
    state_ = SessionState::kFault;
    fault_ = c;
    // Off the skin where the arm can still be steered; braking where it cannot (no usable q) or
    // was told to stop.
    const bool steerable = c != FaultCause::kInvalidRobotState && c != FaultCause::kRobotStateStale &&
                           c != FaultCause::kRobotStateFrozen && c != FaultCause::kStopRequested &&
                           c != FaultCause::kKinematics && c != FaultCause::kStalled &&
                           c != FaultCause::kContactPersists;
    fault_motion_ = moving && steerable ? FaultMotion::kRetract : FaultMotion::kBrake;
    begin_retraction();
    ctrl_.reset();
  }

  void reset_to_home() {
    state_ = SessionState::kHome;
    fault_ = FaultCause::kNone;
    fault_motion_ = FaultMotion::kNone;
    ctrl_.reset();
    control_ = ControlOutput<double>{};
  }

  void try_start(const SessionInput& in, bool q_fresh, SessionOutput& out) {
    refusal_[0] = '\0';
    if (!q_fresh) {
      std::snprintf(refusal_.data(), refusal_.size(), "start refused: the joint positions are stale or not finite");
      out.flags.start_refused = true;
      return;
    }
    const RobotModel& m = ctrl_.settings().robot;
    const double margin = ctrl_.settings().joint_guard.limit_margin;
    for (int i = 0; i < 7; ++i) {
      const auto j = static_cast<std::size_t>(i);
      const double hi = m.q_max[j] - margin, lo = m.q_min[j] + margin;
      if (in.q(i) > hi || in.q(i) < lo) {
        const bool upper = in.q(i) > hi;
        std::snprintf(refusal_.data(), refusal_.size(),
                      "start refused: joint %d at %.4f rad is inside its %s soft band (limit %.4f rad, band %.3f rad); "
                      "move it out first",
                      i + 1, in.q(i), upper ? "upper" : "lower", upper ? m.q_max[j] : m.q_min[j], margin);
        out.flags.start_refused = true;
        return;
      }
    }
    // Near a singularity the guard slows the whole command toward zero: the scan would crawl.
    Eigen::Matrix<double, 6, 7> J;
    Eigen::Isometry3d T;
    ctrl_.kinematics().jacobian(in.q, J, T);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(J * J.transpose());  // as the guard
    const double sigma = std::sqrt(std::max(es.eigenvalues()(0), 0.0));
    const double threshold = ctrl_.settings().joint_guard.singular_threshold;
    if (!(sigma >= threshold)) {
      std::snprintf(refusal_.data(), refusal_.size(),
                    "start refused: the arm is near a singularity (sigma_min %.4f m/rad, below %.3f m/rad); "
                    "move it away first",
                    sigma, threshold);
      out.flags.start_refused = true;
      return;
    }
    ctrl_.reset();
    shaper_.reset();
    average_.reset();
    control_ = ControlOutput<double>{};
    last_normal_stamp_ = last_control_ = nan();
    normal_sigma_ = 0;
    frame_pending_ = cap_latched_ = false;
    touched_ = false;
    start_time_ = in.now;
    start_T_ = T_;
    start_q_ = in.q;
    start_tip_ = T_.translation();
    state_ = SessionState::kLanding;
  }

  void begin_leaving() {
    state_ = SessionState::kLeaving;
    touches_ = 0;
    begin_retraction();
    ctrl_.reset();
  }

  /// A retraction starts here: its last contact and its origin (retracted_too_far).
  void begin_retraction() { anchor_ = retract_from_ = T_.translation(); }

  /// The snapshot's capture time, its normal into the base frame (pushed into the average) and
  /// its min(d_z) for the next control step. False when the capture time cannot be used.
  bool take_frame(double now) {
    const PerceptionResult& pr = snapshot_.result;
    const bool ok1 = pr.counts.cam1_in > 0 && std::isfinite(snapshot_.cam1_stamp);
    const bool ok2 = pr.counts.cam2_in > 0 && std::isfinite(snapshot_.cam2_stamp);
    const double t = ok1 && ok2 ? std::max(snapshot_.cam1_stamp, snapshot_.cam2_stamp)
                     : ok1      ? snapshot_.cam1_stamp
                     : ok2      ? snapshot_.cam2_stamp
                                : nan();
    Eigen::Matrix3d R;
    if (!(std::isfinite(t) && now - t <= settings_.frame_max_age && history_.lookup(t, R))) return false;
    frame_pending_ = true;
    frame_near_dz_ = double(pr.near_dz);
    if (pr.estimate.valid()) {
      const Vector3 n = R * pr.estimate.normal_probe.cast<double>();
      Vector3 mean;
      const Status s = average_.push(n, mean);
      if ((s == Status::kOk || s == Status::kDegenerate) && !(t <= last_normal_stamp_)) {
        last_normal_stamp_ = t;
        normal_sigma_ = double(pr.estimate.sigma_deg) * kRadPerDeg<double>;  // the newest normal's
      }
    }
    return true;
  }

  /// The moving average of the base-frame normals, in this tick's probe frame (unit, eq. (1)'s
  /// sign rule keeps z >= 0 for a normal the probe can reach). False when there is none.
  bool normal_in_probe(Vector3& n_probe) const {
    Vector3 mean;
    if (average_.value(mean) != Status::kOk) return false;
    const double len = mean.norm();
    if (!(len > 1e-9)) return false;
    n_probe = T_.linear().transpose() * (mean / len);
    return n_probe.allFinite();
  }

  void control_step(const SessionInput& in, const Vector3& n_probe, bool have_normal) {
    ControlInput<double> ci;
    ci.normal_smoothed = true;
    ci.normal_valid = have_normal;
    ci.normal_probe = n_probe;
    ci.normal_time = last_normal_stamp_;
    ci.normal_sigma = normal_sigma_;
    ci.force_z = in.force_z;
    ci.force_time = in.force_stamp;
    ci.near_dz = frame_pending_ ? frame_near_dz_ : nan();
    ci.joystick = in.joystick;
    ci.now = in.now;
    ci.dt = std::isfinite(last_control_) && in.now > last_control_ ? in.now - last_control_ : 1.0 / 30.0;
    ci.q = in.q;
    control_status_ = ctrl_.update(ci, control_);
    last_control_ = in.now;
    if (std::isfinite(control_.force_normal)) cap_latched_ = control_.force_normal > ctrl_.settings().safety.force_cap;
    frame_pending_ = false;
    if (control_status_ == Status::kDegenerate) {
      enter_fault(FaultCause::kKinematics);
    } else if (state_ == SessionState::kLanding && control_.stage == ContactStage::kScanning) {
      state_ = SessionState::kScanning;
    }
  }

  /// The operator's slide (b's x and y, eq. (7)) never goes into the body: its part along the
  /// normal n_probe (into the body), where positive, is taken out, so a probe still tilted on
  /// the skin slides along it and the force law alone presses. Sliding in the tilted probe's own
  /// x-y plane went sin(tilt) of the slide into the skin (the combined settings sweep, FR3 joint:
  /// 54 mm/s into 2.8 N/mm skin at a 30 deg tilt, 56 N against a 25 N cap).
  static void slide_along_skin(const Vector3& n_probe, Vector6& b) {
    const Vector3 slide(b(0), b(1), 0.0);
    const double into = slide.dot(n_probe);
    if (into > 0.0) b.head<3>() -= into * n_probe;
  }

  /// The tilt part of the body twist b (omega_x, omega_y) turns the probe toward n_probe only,
  /// and no faster than K_p of eq. (2) times the angle left: between frames this is eq. (2)'s
  /// P term at 1 kHz, so the probe comes to rest on the normal and never turns past it. True
  /// when it changed the command by more than numerics.
  bool limit_tilt(const Vector3& n_probe, Vector6& b) const {
    const Eigen::Vector2d a(-n_probe.y(), n_probe.x());  // z x n: the axis that turns z onto n
    const Eigen::Vector2d w(b(3), b(4));
    const double s = a.norm();
    Eigen::Vector2d limited = Eigen::Vector2d::Zero();
    if (s > 1e-12) {
      const Eigen::Vector2d u = a / s;
      const double e = std::atan2(s, n_probe.z());
      const double c = std::clamp(w.dot(u), 0.0, ctrl_.settings().orientation.kp * e);
      limited = c * u;
    }
    b(3) = limited.x();
    b(4) = limited.y();
    return (limited - w).norm() > 1e-9;
  }

  /// Retraction speed [m/s] for a contact force F [N]: above the cap cap_retract_speed, else
  /// the larger of retract_floor and the controller's retract_speed; at most max_linear_speed.
  double retract_speed(double F) const {
    const SafetySettings& sf = ctrl_.settings().safety;
    const double v = std::isfinite(F) && F > sf.force_cap ? settings_.cap_retract_speed
                                                          : std::max(sf.retract_speed, settings_.retract_floor);
    return std::min(v, sf.max_linear_speed);
  }

  /// True once the force has stayed below `contact` over `need` [m] of travel since the last
  /// contact (or since the anchor, without a fresh reading).
  bool left_skin(bool touching, double need) {
    if (touching) {
      anchor_ = T_.translation();
      return false;
    }
    // Only distance counts: a tip behind its start pose is not off the skin once the scan has
    // slid it along a tilted skin (session sweep, Panda run 94: the return began at 0.66 N and
    // dragged the tip 5.4 mm along the skin).
    return (T_.translation() - anchor_).norm() >= need;
  }

  /// The retraction has gone SessionSettings::retract_max from where it began.
  bool retracted_too_far() const { return (T_.translation() - retract_from_).norm() > settings_.retract_max; }

  /// Off the skin at v [m/s]: along the skin's normal out of the body (the smoothed normal the
  /// cameras measured, expressed in this tick's probe frame; -z of the probe without one), so a
  /// probe still tilted on the skin lifts off without sliding along it. When a joint's bound
  /// blocks that (a joint at or braking toward its soft limit, on the Cartesian path the robot's
  /// own inverse giving it a share), the probe also turns about its tip, which moves the tip
  /// not at all: the least rotation that leaves each blocked joint no share of the lift
  /// (with_turn). Only then along a direction tilted 15 deg from the normal, with or without
  /// the turn, the one that keeps the most speed along it (the joint guard of the path at q:
  /// eq. (5) undamped on the Cartesian path, with the null space on the joint path); 30 and 45
  /// deg slid the tip tan(tilt) of the rise along the skin (FR3 joint run 86: 1.3 mm). When none
  /// is free the guard stops the motion: never a push, never a joint toward its limit.
  void retract(const Vector7& q, double v, bool touching) {
    Vector3 n = Vector3::UnitZ();
    if (!normal_in_probe(n) || !(n.z() > 0.5)) n = Vector3::UnitZ();  // within 60 deg of the axis
    const Vector3 d0 = -n;
    Eigen::Matrix<double, 6, 7> J;
    Eigen::Isometry3d T;
    ctrl_.kinematics().jacobian(q, J, T);
    const bool nullspace = settings_.path == CommandPath::kJointVelocity;
    const RobotModel& m = ctrl_.settings().robot;
    const JointGuardSettings& g = ctrl_.settings().joint_guard;
    Vector7 lo, hi;
    joint_velocity_bounds(m, g, q, lo, hi);
    // The robot's own undamped inverse J^+ = J^T (J J^T)^-1 (eq. (5)): each joint's share of a twist.
    const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(J * J.transpose());
    const bool invertible = ldlt.info() == Eigen::Success;
    const double w_max = ctrl_.settings().safety.max_angular_speed;
    // The speed kept along d0 (share of v) for the base-frame twist V, as the path's guard bounds it.
    const auto kept_by = [&](const Vector6& V, const Vector3& d_probe) {
      Vector7 qd;
      Vector6 V_out;
      JointGuardReport rep;
      const Status st = guard_tip_twist(m, g, J, q, V, nullspace, qd, V_out, rep);
      if (st == Status::kNonFiniteInput) return 0.0;
      return rep.scale * d_probe.dot(d0) * (V.head<3>().norm() / v);
    };
    // The turn bounded: |w| <= max_angular_speed (the whole twist scaled, a freed joint's share
    // stays 0), and no corner of the probe face into the body.
    const auto bound_turn = [&](Vector6& V) {
      const double wn = V.tail<3>().norm();
      if (!std::isfinite(wn)) return false;
      if (wn > w_max) V *= w_max / wn;
      // No corner of the probe face may move into the body: in the probe frame a corner r of
      // the face moves along the axis by v_z + (w x r)_z = v_z + w_x r_y - w_y r_x, so the turn
      // is cut to |w_x| h_y + |w_y| h_x <= -v_z (the lift keeps every corner off the skin).
      const Vector3 vp = T_.linear().transpose() * V.head<3>(), wp = T_.linear().transpose() * V.tail<3>();
      const double edge = std::fabs(wp.x()) * settings_.face_half_y + std::fabs(wp.y()) * settings_.face_half_x;
      if (edge > 0.0 && vp.z() + edge > 0.0) {
        const double keep = std::max(0.0, -vp.z()) / edge;
        V.tail<3>() *= keep;
      }
      return true;
    };
    // The linear part v R d plus the rotation about the tip that frees the blocked joints
    // (turn_to_free), bounded.
    const auto with_turn = [&](const Vector3& d_probe, Vector6& V) {
      V << v * (T_.linear() * d_probe), Vector3::Zero();
      return invertible && turn_to_free(J, ldlt, lo, hi, V) && bound_turn(V);
    };
    // Near a singularity, where the lift alone lowers sigma_min (the guard slows it toward
    // zero), the least turn about the tip that makes sigma_min rise instead: its rate is
    // grad(sigma_min) . J^+ [v; w] (detail::sigma_gradient), linear in w (Panda Cartesian run
    // 58: a landing near the wrist singularity crept off the skin at 0.04 % of its speed).
    const auto with_escape = [&](const Vector3& d_probe, Vector6& V) {
      V << v * (T_.linear() * d_probe), Vector3::Zero();
      if (!invertible) return false;
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(J * J.transpose());
      if (es.info() != Eigen::Success || !(es.eigenvalues()(0) < g.singular_threshold * g.singular_threshold))
        return false;
      const Vector6 c = ldlt.solve(J * detail::sigma_gradient(J, es));  // (J^+)^T grad
      const double rate = c.dot(V), cw = c.tail<3>().squaredNorm();
      if (!(rate < 0.0) || !(cw > 0.0)) return false;
      V.tail<3>() = (-1.1 * rate / cw) * c.tail<3>();  // rises at a tenth of the fall it replaces
      return bound_turn(V);
    };
    Vector6 best;
    best << v * (T_.linear() * d0), Vector3::Zero();
    double kept = kept_by(best, d0);
    const auto consider = [&](const Vector6& V, const Vector3& d) {  // keep V when it keeps more
      const double k = kept_by(V, d);
      if (k > kept + 1e-6) {
        kept = k;
        best = V;
      }
    };
    Vector6 V;
    if (kept < 0.5 && with_turn(d0, V)) consider(V, d0);
    if (kept < 0.5 && with_escape(d0, V)) consider(V, d0);
    // The least tilt that keeps half the speed: the tip slides along the skin by tan(tilt) of
    // what it rises while still in contact.
    if (kept < 0.5) {
      const Vector3 e1 = d0.unitOrthogonal(), e2 = d0.cross(e1);
      constexpr double kTilt = 0.2618;  // 15 deg
      const double c = std::cos(kTilt), s = std::sin(kTilt);
      const Vector3 tilted[4] = {c * d0 + s * e1, c * d0 - s * e1, c * d0 + s * e2, c * d0 - s * e2};
      for (const Vector3& d : tilted) {
        V << v * (T_.linear() * d), Vector3::Zero();
        consider(V, d);
        if (with_turn(d, V)) consider(V, d);
      }
    }
    // After the finish, nothing free on the skin (`touching`): stand still (kStalled follows)
    // rather than let the joint path's null-space terms (centering, the way out of a
    // singularity) move the arm while the probe is on the skin; their tip motion is zero only
    // to first order (FR3 joint run 8: 1.5 mm along the skin at 3 N). A fault's retraction
    // keeps them: off the skin is its goal (FR3 joint outage run 8 got off only through them).
    if (kept < 0.05 && touching) {
      brake();
      return;
    }
    shaper_.set_target_tip_twist(best);
  }

  /// V's rotation about the tip w changed by the least amount that leaves every joint whose
  /// bound V's share exceeds (J^+ V, eq. (5) undamped, ldlt of J J^T; at most 3: w has 3
  /// components) half its bound, or, inside its soft band (bound 0), a crawl away from the
  /// limit (1 mrad/s): exactly 0 would be cut by the guard on round-off. Two passes, for a joint
  /// the first turn blocks. False when no joint is blocked or the turn cannot free them.
  static bool turn_to_free(const Eigen::Matrix<double, 6, 7>& J, const Eigen::LDLT<Eigen::Matrix<double, 6, 6>>& ldlt,
                           const Vector7& lo, const Vector7& hi, Vector6& V) {
    const Vector3 w0 = V.tail<3>();
    Eigen::Matrix3d Rw = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    bool taken[7] = {false, false, false, false, false, false, false};
    int k = 0;
    for (int pass = 0; pass < 2; ++pass) {
      const Vector7 share = J.transpose() * ldlt.solve(V);
      for (int i = 0; i < 7 && k < 3; ++i) {
        if (taken[i] || !(share(i) > hi(i) + 1e-12 || share(i) < lo(i) - 1e-12)) continue;
        taken[i] = true;
        // Row i of J^+ = J^T (J J^T)^-1: (J J^T)^-1 J e_i, symmetric.
        const Vector6 row = ldlt.solve(J.col(i));
        Rw.row(k) = row.tail<3>().transpose();
        const double bound = share(i) > hi(i) ? hi(i) : lo(i), out = share(i) > hi(i) ? 1.0 : -1.0;
        const double target = out * bound > 0 ? 0.5 * bound : -out * std::min(1e-3, 0.5 * std::fabs(out > 0 ? lo(i) : hi(i)));
        b(k) = row.head<3>().dot(V.head<3>()) + row.tail<3>().dot(w0) - target;
        ++k;
      }
      if (k == 0) return false;
      const Eigen::JacobiSVD<Eigen::Matrix3d> svd(Rw, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Eigen::Vector3d sv = svd.singularValues();
      if (!(sv(0) > 0)) return false;
      // Least-norm change dw with Rw dw = -b, blocked rows only (the rest of Rw is zero).
      Eigen::Vector3d dw = Eigen::Vector3d::Zero();
      const Eigen::Vector3d ub = svd.matrixU().transpose() * (-b);
      for (int c = 0; c < 3; ++c)
        if (sv(c) > 1e-6 * sv(0)) dw += (ub(c) / sv(c)) * svd.matrixV().col(c);
      if ((Rw * dw + b).norm() > 1e-9 * std::max(1.0, b.norm())) return false;  // not freed
      V.tail<3>() = w0 + dw;
    }
    return V.allFinite();
  }

  void brake() { shaper_.set_target_qdot(Vector7::Zero()); }

  /// Body twist in the probe frame of this tick (eq. (7)) to the tip twist in the base frame.
  void set_body_target(const Vector6& b) {
    Vector6 V;
    V.head<3>() = T_.linear() * b.head<3>();
    V.tail<3>() = T_.linear() * b.tail<3>();
    shaper_.set_target_tip_twist(V);
  }

  /// The return's target this tick; true when the start pose is reached. Both paths aim the
  /// tip at its start pose: the position error and the rotation vector of start_R R^T, each at
  /// return_gain and bounded. A joint-space motion would not keep the tip off the skin on its
  /// way (the joints' straight line bends the tip's path: with q_dot = return_gain (q_start - q)
  /// on the joint path the session sweep's tips dragged up to 113 mm along the skin), and on the
  /// Cartesian path it would never end: the robot's own inverse drops its null-space part.
  bool return_step(const Vector7& q) {
    const SessionSettings& s = settings_;
    const Vector3 ep = start_T_.translation() - T_.translation();
    const Eigen::AngleAxisd aa(start_T_.linear() * T_.linear().transpose());
    const Vector3 er = aa.angle() * aa.axis();
    if (ep.norm() <= s.home_tolerance_pos && aa.angle() <= s.home_tolerance_rot) return true;
    Vector6 V;
    Eigen::Vector3d v = s.return_gain * ep, w = s.return_gain * er;
    saturate_norm(v, s.return_max_speed);
    saturate_norm(w, s.return_max_rot);
    V << v, w;
    // A joint whose bound blocks the way home (at or braking toward its soft limit; on the
    // Cartesian path the robot's own inverse gives it a share): the tip's path stays, the turn
    // about it changes least to free the joint (FR3 Cartesian run 39: joint 7 in its band after
    // the twist, the return stopped 3 mm off the skin). Off the skin, a rotation about the tip
    // leaves the tip where the return puts it. Not on the joint path: there the guard holds a
    // joint at its bound while the other six carry the whole twist, and the turn traded the
    // return's rotation for the held joint's (session sweep, joint path: Panda run 74, iiwa 14
    // runs 24, 46, 81 stalled with it and went home without it).
    // On the joint path the self-motion goes toward the start's joints rather than mid-range:
    // where the return arrives the arm was before, clear of its limits (session sweep, FR3
    // joint run 26: joints 1 and 4 at their soft limits, home only with it).
    if (settings_.path == CommandPath::kJointVelocity) shaper_.set_nullspace_center(start_q_);
    if (settings_.path == CommandPath::kCartesianVelocity) {
      Eigen::Matrix<double, 6, 7> J;
      Eigen::Isometry3d T;
      ctrl_.kinematics().jacobian(q, J, T);
      const Eigen::LDLT<Eigen::Matrix<double, 6, 6>> ldlt(J * J.transpose());
      Vector7 lo, hi;
      joint_velocity_bounds(ctrl_.settings().robot, ctrl_.settings().joint_guard, q, lo, hi);
      Vector6 Vf = V;
      if (ldlt.info() == Eigen::Success && turn_to_free(J, ldlt, lo, hi, Vf)) {
        const double wn = Vf.tail<3>().norm(), w_max = ctrl_.settings().safety.max_angular_speed;
        if (wn > w_max) Vf *= w_max / wn;
        V = Vf;
      }
    }
    shaper_.set_target_tip_twist(V);
    return false;
  }

  /// Returning: the pose error left, position + 0.1 m x angle [m] (leaving: 0, its progress
  /// is the tip's travel since the window began).
  double progress_measure() const {
    if (state_ == SessionState::kLeaving) return 0.0;
    const Eigen::AngleAxisd aa(start_T_.linear() * T_.linear().transpose());
    return (start_T_.translation() - T_.translation()).norm() + 0.1 * aa.angle();
  }
  /// No progress since the window began at stall_ref_ (progress_measure() then).
  bool stalled(double e) const {
    if (state_ == SessionState::kLeaving)
      return (T_.translation() - stall_tip_).norm() < 0.05 * settings_.retract_floor * settings_.stall_time;
    return e > 0.98 * stall_ref_;
  }

  Status summarize(const SessionOutput& out, Status shaper_status) const {
    if (state_ == SessionState::kFault) return Status::kFault;
    if (shaper_status == Status::kNonFiniteInput) return Status::kNonFiniteInput;
    if (out.flags.force_cap) return Status::kForceCapExceeded;
    if (out.flags.force_stale && active()) return Status::kForceStale;
    if (shaper_status == Status::kJointLimit || out.flags.start_refused) return Status::kJointLimit;
    if (out.flags.perception_hold) return Status::kWatchdogTimeout;
    if (shaper_status == Status::kNearSingular) return Status::kNearSingular;
    if (in_task()) return control_status_;
    return Status::kOk;
  }

  SessionSettings settings_{};
  ProbeController<double> ctrl_{};
  JointSpaceShaper<double> shaper_{};
  NormalMovingAverage<double> average_{};  // of the base-frame normals
  PoseHistory history_{};
  PerceptionMailbox mailbox_{};
  PerceptionSnapshot snapshot_{};
  ControlOutput<double> control_{};
  Status control_status_ = Status::kOk;
  SessionState state_ = SessionState::kHome;
  FaultCause fault_ = FaultCause::kNone;
  FaultMotion fault_motion_ = FaultMotion::kNone;
  Eigen::Isometry3d T_ = Eigen::Isometry3d::Identity();        // base_T_probe at this tick's q
  Eigen::Isometry3d start_T_ = Eigen::Isometry3d::Identity();  // at the start request
  Vector3 start_tip_ = Vector3::Zero();
  Vector7 start_q_ = Vector7::Zero();  // the joints at the start request
  double stall_since_ = nan();  // start of the progress window (leaving, returning) [s]
  double stall_ref_ = 0;        // progress_measure() then
  Vector3 stall_tip_ = Vector3::Zero();  // the tip then
  int touches_ = 0;                      // the return touching the skin again since the finish
  SessionState stall_state_ = SessionState::kHome;
  Vector3 anchor_ = Vector3::Zero();  // where the last contact was (leaving, fault retraction)
  Vector3 retract_from_ = Vector3::Zero();  // where this retraction began
  static constexpr int kTouchTicks = 5;     // readings in a row that say the probe is on the skin
  int touch_ticks_ = 0;
  bool touched_ = false;  // on the skin (touching) at some tick since the start
  Vector7 prev_q_ = Vector7::Zero();
  bool have_prev_q_ = false;
  double frozen_travel_ = 0;  // commanded joint travel with q unchanged [rad]
  double start_time_ = 0, last_control_ = nan(), last_normal_stamp_ = nan(), force_missing_since_ = nan();
  double normal_sigma_ = 0;  // the newest normal's stated uncertainty [rad]
  double frame_near_dz_ = nan();
  bool frame_pending_ = false;  // a usable frame not yet given to the laws
  bool cap_latched_ = false;    // above the cap since the laws last saw the force
  std::array<char, 200> refusal_{};
};

}  // namespace asee
