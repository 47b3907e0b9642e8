// SPDX-License-Identifier: MIT
// The 1 kHz callback of the example, as a class the tests drive inside franka::Robot::control.
// Every 1 ms period, with the robot's state:
//   1. reads the joints and the contact force along the probe axis (robot_state_input.hpp);
//   2. takes the newest perception result from the mailbox, if any, and on each new one runs
//      the workflow and the 30 Hz control laws once (asee::Pipeline::control_step); with no new
//      result for stale_after [s] it runs them anyway without a normal or a distance (min(d_z)
//      NaN: landing stops, the force law and the return home go on, the watchdogs age);
//   3. hands the step's target to the JointSpaceShaper (a tip twist, or joint velocities while
//      returning home) and streams the shaped command: CartesianVelocities (O_dP_EE, EE = probe
//      tip, base frame, [v; w]) or JointVelocities.
// The loop ends the motion (franka::MotionFinished, at rest) after a scan once the workflow is
// home again, on the operator's stop, when the tip leaves a sphere of max_travel around where it
// started, or on a robot state it cannot use; it brakes to rest first, along the shaper's
// jerk-limited ramps (a zero joint velocity target: see control_step()). libfranka's defaults
// stay on (limit_rate = true, 100 Hz low-pass): the shaper keeps every command inside the arm's
// limits, so libfranka's limiter never changes it (its first-order 100 Hz low-pass still smooths it).
// No allocation, no lock, no system call besides the clock, in the callback.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>
#include <franka/control_types.h>
#include <franka/duration.h>
#include <franka/robot_state.h>

#include "asee/control/joint_space_shaper.hpp"
#include "asee/pipeline/pipeline.hpp"
#include "asee/robot/robot_model.hpp"
#include "asee_franka/operator_requests.hpp"
#include "asee_franka/perception_mailbox.hpp"
#include "asee_franka/robot_state_input.hpp"

namespace asee_franka {

struct ScanLoopSettings {
  asee::CommandPath path = asee::CommandPath::kCartesianVelocity;
  /// No new perception result for this long: run the control step without a normal or a
  /// distance [s] (three frames at 30 Hz).
  double stale_after = 0.1;
  /// The motion stops when the probe tip is farther than this from where it started [m]: a
  /// bound on what a wrong normal or distance can do before anyone reacts.
  double max_travel = 0.15;
};

/// Why the motion ended (kRunning while it has not).
enum class LoopEnd : std::uint8_t {
  kRunning = 0,
  kScanDone,       ///< back home after a scan
  kStopRequested,  ///< OperatorRequests::stop
  kTravelLimit,    ///< the tip left the max_travel sphere
  kInvalidState,   ///< non-finite joint positions from the robot
};

constexpr const char* to_string(LoopEnd e) {
  switch (e) {
    case LoopEnd::kRunning: return "running";
    case LoopEnd::kScanDone: return "scan done, back home";
    case LoopEnd::kStopRequested: return "stop requested";
    case LoopEnd::kTravelLimit: return "probe tip left the travel limit";
    case LoopEnd::kInvalidState: return "invalid robot state";
  }
  return "unknown";
}

/// What the loop did, readable from any thread while it runs (relaxed atomics).
struct LoopTelemetry {
  std::atomic<std::uint64_t> ticks{0};               ///< 1 ms periods
  std::atomic<std::uint64_t> control_steps{0};       ///< Pipeline::control_step calls
  std::atomic<std::uint64_t> perception_results{0};  ///< new results taken from the mailbox
  std::atomic<std::uint64_t> stale_steps{0};         ///< control steps without a new result
  std::atomic<std::uint64_t> near_singular_ticks{0}, joint_limit_ticks{0};  ///< shaper reports
  std::atomic<std::uint8_t> state{0};                ///< asee::WorkflowState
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

  /// `pipeline` is configured by the caller (rig, controller and workflow settings) and used
  /// only for control_step; perception runs elsewhere and arrives through `mailbox`.
  ScanLoop(const asee::RobotModel& model, const ScanLoopSettings& settings, asee::Pipeline<>& pipeline,
           PerceptionMailbox& mailbox, OperatorRequests& requests, LoopClock clock)
      : settings_(settings), pipeline_(pipeline), mailbox_(mailbox), requests_(requests), clock_(clock) {
    asee::JointShaperSettings js;
    js.path = settings.path;
    flange_T_probe_ = pipeline.controller.settings().flange_T_probe;
    shaper_.configure(model, js, flange_T_probe_);
    kin_.set_flange_T_probe(flange_T_probe_);
  }

  /// franka::Robot::control callback, Cartesian velocity interface.
  franka::CartesianVelocities cartesian(const franka::RobotState& s, franka::Duration) {
    const asee::JointShaperOutput& o = tick(s);
    const Vector6& v = o.tip_twist_base;
    franka::CartesianVelocities c{{v(0), v(1), v(2), v(3), v(4), v(5)}};
    return finished_ ? franka::MotionFinished(c) : c;
  }

  /// franka::Robot::control callback, joint velocity interface.
  franka::JointVelocities joint(const franka::RobotState& s, franka::Duration) {
    const asee::JointShaperOutput& o = tick(s);
    const Eigen::Matrix<double, 7, 1>& v = o.qdot;
    franka::JointVelocities c{{v(0), v(1), v(2), v(3), v(4), v(5), v(6)}};
    return finished_ ? franka::MotionFinished(c) : c;
  }

  const LoopTelemetry& telemetry() const { return telemetry_; }
  LoopEnd end() const { return end_; }
  /// The last 1 ms period's shaper output and control step (for tests and logs).
  const asee::JointShaperOutput& last_command() const { return command_; }
  const asee::FrameOutput* last_step() const { return step_; }

 private:
  const asee::JointShaperOutput& tick(const franka::RobotState& s) {
    const double now = clock_(s);
    const Vector7 q = joint_positions(s);
    const double force_z = force_along_probe_z(s, probe_R_K(s, flange_T_probe_));
    telemetry_.ticks.fetch_add(1, std::memory_order_relaxed);
    telemetry_.force_z.store(force_z, std::memory_order_relaxed);

    if (end_ == LoopEnd::kRunning) check_bounds(q);
    if (end_ == LoopEnd::kRunning && requests_.stop.load(std::memory_order_acquire)) end_ = LoopEnd::kStopRequested;

    const bool fresh = mailbox_.read(snapshot_);
    if (fresh) telemetry_.perception_results.fetch_add(1, std::memory_order_relaxed);
    if (end_ == LoopEnd::kRunning && (fresh || !(now - last_step_time_ < settings_.stale_after))) {
      control_step(s, q, force_z, now, fresh);
    }
    if (end_ != LoopEnd::kRunning) shaper_.set_target_qdot(Vector7::Zero());  // brake to rest

    const asee::Status st = shaper_.step(q, command_);
    if (st == asee::Status::kNearSingular) telemetry_.near_singular_ticks.fetch_add(1, std::memory_order_relaxed);
    if (st == asee::Status::kJointLimit) telemetry_.joint_limit_ticks.fetch_add(1, std::memory_order_relaxed);
    // At rest only when the stream is exactly zero: libfranka refuses to finish a moving motion.
    finished_ = end_ != LoopEnd::kRunning && command_.qdot.isZero(0.0) && shaper_.velocity().isZero(0.0);
    telemetry_.end.store(static_cast<std::uint8_t>(end_), std::memory_order_relaxed);
    return command_;
  }

  void check_bounds(const Vector7& q) {
    if (!q.allFinite()) {
      end_ = LoopEnd::kInvalidState;
      return;
    }
    Eigen::Isometry3d T;
    kin_.forward(q, T);
    if (!started_) {
      start_tip_ = T.translation();
      started_ = true;
    }
    const double travel = (T.translation() - start_tip_).norm();
    telemetry_.travel.store(travel, std::memory_order_relaxed);
    if (travel > settings_.max_travel) end_ = LoopEnd::kTravelLimit;
  }

  void control_step(const franka::RobotState&, const Vector7& q, double force_z, double now, bool fresh) {
    asee::FrameInput in;
    in.q = q;
    in.now = now;
    in.force_z = force_z;
    in.force_stamp = now;
    in.cam1_stamp = snapshot_.cam1_stamp;
    in.cam2_stamp = snapshot_.cam2_stamp;
    in.request.start = take(requests_.start);
    in.request.finish = take(requests_.finish);
    in.request.reset_fault = take(requests_.reset_fault);
    // The joystick is the integrator's device: none in this example (zero axes).
    if (!fresh) {
      // No new frame: the last one's normal was used already, and its distance is old.
      stale_ = snapshot_.result;
      stale_.estimate.status = asee::Status::kWatchdogTimeout;
      stale_.min_dz = std::numeric_limits<float>::quiet_NaN();
      telemetry_.stale_steps.fetch_add(1, std::memory_order_relaxed);
    }
    const asee::PerceptionResult& pr = fresh ? snapshot_.result : stale_;
    step_ = &pipeline_.control_step(pr, pr.counts.cam1_in > 0, pr.counts.cam2_in > 0, in);
    last_step_time_ = now;
    telemetry_.control_steps.fetch_add(1, std::memory_order_relaxed);
    telemetry_.state.store(static_cast<std::uint8_t>(step_->state), std::memory_order_relaxed);

    switch (step_->state) {
      case asee::WorkflowState::kLanding:
      case asee::WorkflowState::kScanning:
        shaper_.set_target_tip_twist(step_->command_tip_base);
        break;
      case asee::WorkflowState::kReturning:
        shaper_.set_target_qdot(step_->command_qdot);  // the return home is a joint-space motion
        scanned_ = true;
        break;
      case asee::WorkflowState::kHome:
      case asee::WorkflowState::kFault:
        // No motion. Not a zero tip twist: on the joint path the shaper adds its null-space
        // joint centering to any twist target, zero included, and the arm would keep moving.
        shaper_.set_target_qdot(Vector7::Zero());
        break;
    }
    if (scanned_ && step_->state == asee::WorkflowState::kHome) end_ = LoopEnd::kScanDone;
  }

  ScanLoopSettings settings_;
  asee::Pipeline<>& pipeline_;
  PerceptionMailbox& mailbox_;
  OperatorRequests& requests_;
  LoopClock clock_;
  Eigen::Isometry3d flange_T_probe_ = Eigen::Isometry3d::Identity();
  asee::JointSpaceShaper<double> shaper_;
  asee::PandaKinematics<double> kin_;
  asee::JointShaperOutput command_{};
  PerceptionSnapshot snapshot_{};
  asee::PerceptionResult stale_{};
  const asee::FrameOutput* step_ = nullptr;
  LoopTelemetry telemetry_{};
  LoopEnd end_ = LoopEnd::kRunning;
  double last_step_time_ = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d start_tip_ = Eigen::Vector3d::Zero();
  bool started_ = false, scanned_ = false, finished_ = false;
};

}  // namespace asee_franka
