// SPDX-License-Identifier: MIT
// The 1 kHz callback of the example: a thin driver around asee::ScanSession, as a class the tests
// drive inside franka::Robot::control. Every 1 ms period it turns the robot's state into the
// session's tick (robot_state_input.hpp: the joints, stamped with the loop's clock, and the
// contact force along the probe axis from the external wrench estimate), passes the operator's
// requests, and returns the session's command on the chosen interface: CartesianVelocities
// (O_dP_EE, EE = probe tip, base frame, [v; w]) or JointVelocities. The perception thread
// publishes into session.mailbox(). Everything that must hold each period (the force cap, the
// normal that follows the probe, the watchdogs and faults, leaving the skin and the return) is
// the session's.
// The motion ends (franka::MotionFinished, at rest) once the session is home after a scan, or in a
// fault once its safe motion is over and the arm is at rest (the operator's stop is one): the
// loop then reports why. libfranka's defaults stay on (limit_rate = true, 100 Hz low-pass): the
// session's shaper keeps every command inside the arm's limits, so libfranka's limiter never
// changes it (its first-order 100 Hz low-pass still smooths it).
// No allocation, no lock, no system call besides the clock, in the callback.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>
#include <franka/control_types.h>
#include <franka/duration.h>
#include <franka/robot_state.h>

#include "asee/session/scan_session.hpp"
#include "asee_franka/operator_requests.hpp"
#include "asee_franka/robot_state_input.hpp"

namespace asee_franka {

/// Why the motion ended (kRunning while it has not).
enum class LoopEnd : std::uint8_t {
  kRunning = 0,
  kScanDone,       ///< back home after a scan
  kStopRequested,  ///< OperatorRequests::stop
  kTravelLimit,    ///< the tip left the session's travel box
  kInvalidState,   ///< non-finite joint positions from the robot
  kFault,          ///< another session fault: LoopTelemetry::fault says which
};

constexpr const char* to_string(LoopEnd e) {
  switch (e) {
    case LoopEnd::kRunning: return "running";
    case LoopEnd::kScanDone: return "scan done, back home";
    case LoopEnd::kStopRequested: return "stop requested";
    case LoopEnd::kTravelLimit: return "probe tip left the travel box";
    case LoopEnd::kInvalidState: return "invalid robot state";
    case LoopEnd::kFault: return "session fault";
  }
  return "unknown";
}

/// What the loop did, readable from any thread while it runs (relaxed atomics).
struct LoopTelemetry {
  std::atomic<std::uint64_t> ticks{0};               ///< 1 ms periods
  std::atomic<std::uint64_t> control_steps{0};       ///< runs of the control laws
  std::atomic<std::uint64_t> perception_results{0};  ///< new results taken from the mailbox
  std::atomic<std::uint64_t> stale_steps{0};         ///< control steps without a new result
  std::atomic<std::uint64_t> near_singular_ticks{0}, joint_limit_ticks{0};  ///< statuses
  std::atomic<std::uint8_t> state{0};                ///< asee::SessionState
  std::atomic<std::uint8_t> fault{0};                ///< asee::FaultCause
  std::atomic<std::uint8_t> end{0};                  ///< LoopEnd
  std::atomic<double> force_z{0};                    ///< last F_z [N]
  std::atomic<double> travel{0};                     ///< tip distance from its start [m]
};

/// Clock of the loop [s]; the perception stamps must be on the same one.
using LoopClock = double (*)(const franka::RobotState&);

/// The robot's own clock (RobotState::time), for a robot-side simulation.
inline double robot_time(const franka::RobotState& s) { return s.time.toSec(); }

class ScanLoop {
 public:
  using Vector6 = Eigen::Matrix<double, 6, 1>;

  /// `session` is configured by the caller (the controller's settings with the arm and the rig's
  /// mount, and the session's, whose path this loop streams); perception runs elsewhere and
  /// publishes into session.mailbox().
  ScanLoop(asee::ScanSession& session, OperatorRequests& requests, LoopClock clock)
      : session_(session), requests_(requests), clock_(clock) {
    flange_T_probe_ = session.controller().settings().flange_T_probe;
  }

  /// franka::Robot::control callback, Cartesian velocity interface.
  franka::CartesianVelocities cartesian(const franka::RobotState& s, franka::Duration) {
    const asee::SessionOutput& o = tick(s);
    const Vector6& v = o.tip_twist_base;
    franka::CartesianVelocities c{{v(0), v(1), v(2), v(3), v(4), v(5)}};
    return finished_ ? franka::MotionFinished(c) : c;
  }

  /// franka::Robot::control callback, joint velocity interface.
  franka::JointVelocities joint(const franka::RobotState& s, franka::Duration) {
    const asee::SessionOutput& o = tick(s);
    const Vector7& v = o.qdot;
    franka::JointVelocities c{{v(0), v(1), v(2), v(3), v(4), v(5), v(6)}};
    return finished_ ? franka::MotionFinished(c) : c;
  }

  const LoopTelemetry& telemetry() const { return telemetry_; }
  LoopEnd end() const { return end_; }
  /// The last 1 ms period's output (for tests and logs).
  const asee::SessionOutput& last_output() const { return out_; }

 private:
  const asee::SessionOutput& tick(const franka::RobotState& s) {
    using asee::SessionState;
    asee::SessionInput in;
    in.now = clock_(s);
    in.q = joint_positions(s);
    in.q_stamp = in.now;  // this period's state
    in.force_z = force_along_probe_z(s, probe_R_K(s, flange_T_probe_));
    in.force_stamp = in.now;
    // The joystick is the integrator's device: none in this example (zero axes).
    in.request.start = take(requests_.start);
    in.request.finish = take(requests_.finish);
    in.request.reset_fault = take(requests_.reset_fault);
    in.request.stop = requests_.stop.load(std::memory_order_acquire);
    const asee::Status st = session_.tick(in, out_);

    telemetry_.ticks.fetch_add(1, std::memory_order_relaxed);
    telemetry_.force_z.store(in.force_z, std::memory_order_relaxed);
    if (out_.flags.new_frame) telemetry_.perception_results.fetch_add(1, std::memory_order_relaxed);
    if (out_.flags.control_step) telemetry_.control_steps.fetch_add(1, std::memory_order_relaxed);
    if (out_.flags.control_step && !out_.flags.new_frame) telemetry_.stale_steps.fetch_add(1, std::memory_order_relaxed);
    if (st == asee::Status::kNearSingular) telemetry_.near_singular_ticks.fetch_add(1, std::memory_order_relaxed);
    if (st == asee::Status::kJointLimit) telemetry_.joint_limit_ticks.fetch_add(1, std::memory_order_relaxed);
    telemetry_.state.store(static_cast<std::uint8_t>(out_.state), std::memory_order_relaxed);
    telemetry_.fault.store(static_cast<std::uint8_t>(out_.fault), std::memory_order_relaxed);
    if (out_.state != SessionState::kHome && out_.state != SessionState::kFault) {
      telemetry_.travel.store((session_.pose().translation() - session_.start_pose().translation()).norm(),
                              std::memory_order_relaxed);
    }
    if (out_.state == SessionState::kLeaving || out_.state == SessionState::kReturning) scanned_ = true;

    // At rest only when the stream is exactly zero: libfranka refuses to finish a moving motion.
    const bool at_rest = out_.qdot.isZero(0.0) && session_.shaper().velocity().isZero(0.0);
    if (end_ == LoopEnd::kRunning && at_rest) {
      if (scanned_ && out_.state == SessionState::kHome) end_ = LoopEnd::kScanDone;
      if (out_.state == SessionState::kFault && session_.fault_motion_over()) end_ = end_of(out_.fault);
    }
    finished_ = end_ != LoopEnd::kRunning && at_rest;
    telemetry_.end.store(static_cast<std::uint8_t>(end_), std::memory_order_relaxed);
    return out_;
  }

  static LoopEnd end_of(asee::FaultCause c) {
    switch (c) {
      case asee::FaultCause::kStopRequested: return LoopEnd::kStopRequested;
      case asee::FaultCause::kTravelLimit: return LoopEnd::kTravelLimit;
      case asee::FaultCause::kInvalidRobotState: return LoopEnd::kInvalidState;
      default: return LoopEnd::kFault;
    }
  }

  asee::ScanSession& session_;
  OperatorRequests& requests_;
  LoopClock clock_;
  Eigen::Isometry3d flange_T_probe_ = Eigen::Isometry3d::Identity();
  asee::SessionOutput out_{};
  LoopTelemetry telemetry_{};
  LoopEnd end_ = LoopEnd::kRunning;
  bool scanned_ = false, finished_ = false;
};

}  // namespace asee_franka
