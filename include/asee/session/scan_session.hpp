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
#include "asee/core/instances.hpp"
#include "asee/core/status.hpp"
#include "asee/pipeline/workflow.hpp"
#include "asee/session/force_rate.hpp"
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
  /// The cap acts on the force predicted this far ahead at its rising rate (ForceRate: the slope
  /// of the last 20 ms of readings) [s]: the retraction starts before a reading reaches the cap,
  /// since the 1 kHz stream needs 23-45 ms to reverse within its shares of the arm's limits (the
  /// session sweep's body-rises fault without a lead: 10.0-11.6 N against 10 N; with 0.05 s up
  /// to 9.7 N, with 0.1 s 9.5 N). Breathing (about 12 N/s on 3 N/mm skin) adds 1.2 N. A
  /// constant, not a setting: only the value measured here is known to be safe.
  static constexpr double kCapLead = 0.1;

  using Vector3 = Eigen::Vector3d;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Vector7 = Eigen::Matrix<double, 7, 1>;

  /// The controller's default arm (the Panda), the library's defaults and an identity probe
  /// mount; configure() sets the rig.
  ScanSession() { configure(ProbeControllerSettings<double>{}, SessionSettings{}); }

  /// The controller's settings (the arm, its limits and the probe mount: set once here; the
  /// shaper takes the same arm and joint guard) and the session's. kInvalidArgument, with
  /// nothing changed, when validate_session() refuses them. Resets to home.
  Status configure(const ProbeControllerSettings<double>& c, const SessionSettings& s);

  /// Home, no fault, the stream at rest, every history forgotten (not the mailbox).
  void reset();

  /// The perception thread publishes here (PerceptionMailbox::publish); tick() reads it.
  PerceptionMailbox& mailbox() { return mailbox_; }

  /// One 1 ms period. Writes every field of `out`; the command is always the one to send.
  Status tick(const SessionInput& in, SessionOutput& out);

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

  void enter_fault(FaultCause c);

  void reset_to_home();

  void try_start(const SessionInput& in, bool q_fresh, SessionOutput& out);

  void begin_leaving();

  /// A retraction starts here: its last contact and its origin (retracted_too_far).
  void begin_retraction() { anchor_ = retract_from_ = T_.translation(); }

  /// The snapshot's capture time, its normal into the base frame (pushed into the average) and
  /// its min(d_z) for the next control step. False when the capture time cannot be used.
  bool take_frame(double now);

  /// The moving average of the base-frame normals, in this tick's probe frame (unit, eq. (1)'s
  /// sign rule keeps z >= 0 for a normal the probe can reach). False when there is none.
  bool normal_in_probe(Vector3& n_probe) const;

  /// The laws on this tick's input; `lead` [N] is this tick's kCapLead x the force's rising rate.
  void control_step(const SessionInput& in, const Vector3& n_probe, bool have_normal, double lead);

  /// The operator's slide (b's x and y, eq. (7)) never goes into the body: its part along the
  /// normal n_probe (into the body), where positive, is taken out, so a probe still tilted on
  /// the skin slides along it and the force law alone presses. Sliding in the tilted probe's own
  /// x-y plane went sin(tilt) of the slide into the skin (the combined settings sweep, FR3 joint:
  /// 54 mm/s into 2.8 N/mm skin at a 30 deg tilt, 56 N against a 25 N cap).
  static void slide_along_skin(const Vector3& n_probe, Vector6& b);

  /// The tilt part of the body twist b (omega_x, omega_y) turns the probe toward n_probe only,
  /// and no faster than K_p of eq. (2) times the angle left: between frames this is eq. (2)'s
  /// P term at 1 kHz, so the probe comes to rest on the normal and never turns past it. True
  /// when it changed the command by more than numerics.
  bool limit_tilt(const Vector3& n_probe, Vector6& b) const;

  /// Retraction speed [m/s]: above the cap (a fresh reading with its lead, kCapLead,
  /// or the cap's retraction latched) cap_retract_speed, else the larger of retract_floor and the
  /// controller's retract_speed; at most max_linear_speed.
  double retract_speed(bool above_cap) const;

  /// True once the force has stayed below `contact` over `need` [m] of travel since the last
  /// contact (or since the anchor, without a fresh reading).
  bool left_skin(bool touching, double need);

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
  void retract(const Vector7& q, double v, bool touching);

  /// V's rotation about the tip w changed by the least amount that leaves every joint whose
  /// bound V's share exceeds (J^+ V, eq. (5) undamped, ldlt of J J^T; at most 3: w has 3
  /// components) half its bound, or, inside its soft band (bound 0), a crawl away from the
  /// limit (1 mrad/s): exactly 0 would be cut by the guard on round-off. Two passes, for a joint
  /// the first turn blocks. False when no joint is blocked or the turn cannot free them.
  static bool turn_to_free(const Eigen::Matrix<double, 6, 7>& J, const Eigen::LDLT<Eigen::Matrix<double, 6, 6>>& ldlt,
                           const Vector7& lo, const Vector7& hi, Vector6& V);

  void brake() { shaper_.set_target_qdot(Vector7::Zero()); }

  /// Body twist in the probe frame of this tick (eq. (7)) to the tip twist in the base frame.
  void set_body_target(const Vector6& b);

  /// The return's target this tick; true when the start pose is reached. Both paths aim the
  /// tip at its start pose: the position error and the rotation vector of start_R R^T, each at
  /// return_gain and bounded. A joint-space motion would not keep the tip off the skin on its
  /// way (the joints' straight line bends the tip's path: with q_dot = return_gain (q_start - q)
  /// on the joint path the session sweep's tips dragged up to 113 mm along the skin), and on the
  /// Cartesian path it would never end: the robot's own inverse drops its null-space part.
  bool return_step(const Vector7& q);

  /// Returning: the pose error left, position + 0.1 m x angle [m] (leaving: 0, its progress
  /// is the tip's travel since the window began).
  double progress_measure() const;
  /// No progress since the window began at stall_ref_ (progress_measure() then).
  bool stalled(double e) const;

  Status summarize(const SessionOutput& out, Status shaper_status) const;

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
  ForceRate force_rate_{};      // of the fresh readings along the normal
  std::array<char, 200> refusal_{};
};

}  // namespace asee

#if ASEE_INSTANCE_BODIES
#include "asee/session/scan_session_impl.hpp"
#endif
