// SPDX-License-Identifier: MIT
// The imaging workflow of Sec. II-E (Fig. 3): home -> landing -> scanning (normal positioning,
// force control and teleoperation) -> return home; faults drive it into a safe state.
// `Workflow` is the state machine around a ProbeController: Pipeline runs it once per frame, and
// so can any caller that has the controller's inputs (the ROS control node does).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "asee/control/probe_controller.hpp"
#include "asee/core/status.hpp"

namespace asee {

enum class WorkflowState : std::uint8_t {
  kHome = 0,   ///< at the home configuration, no motion commanded; waits for `start`
  kLanding,    ///< normal positioning on, approaching the body (eq. 4, first case)
  kScanning,   ///< in contact: normal positioning, force control, teleoperation (eqs. 2-7)
  kReturning,  ///< operator finished: joint-space motion back to the home configuration
  kFault,      ///< safe state: zero command until reset_fault
};

constexpr const char* to_string(WorkflowState s) {
  switch (s) {
    case WorkflowState::kHome: return "home";
    case WorkflowState::kLanding: return "landing";
    case WorkflowState::kScanning: return "scanning";
    case WorkflowState::kReturning: return "returning";
    case WorkflowState::kFault: return "fault";
  }
  return "unknown";
}

/// Operator requests for one cycle.
struct WorkflowRequest {
  bool start = false;        ///< home -> landing
  bool finish = false;       ///< scanning (or landing) -> returning
  bool reset_fault = false;  ///< fault -> home (once the cause has cleared)
};

/// Why the workflow entered kFault.
enum class FaultCause : std::uint8_t {
  kNone = 0,
  kInvalidRobotState,  ///< joint positions, time or interval not finite or out of range
  kKinematics,         ///< the Jacobian could not be inverted
  kForceLost,          ///< no fresh force reading for longer than fault_force_lost [s]
  // ScanSession's 1 kHz supervisor (session/scan_session.hpp):
  kRobotStateStale,    ///< joint positions stamped longer ago than SessionSettings::q_timeout
  kRobotStateFrozen,   ///< joint positions bitwise unchanged while the stream moved the arm
  kForceHardLimit,     ///< contact force above the hard tier (hard_cap_factor x the cap)
  kPerceptionLost,     ///< no new normal for SessionSettings::perception_lost
  kTravelLimit,        ///< the tip left the travel box around its start
  kStopRequested,      ///< the operator's stop
  /// The retraction or the return made no progress over SessionSettings::stall_time: the joint
  /// guard holds it (a joint at its soft limit, or a singularity the path's inverse crawls
  /// at), and no way off the skin or home is left that moves no joint toward its limit.
  kStalled,
  /// The force still read contact after the retraction had gone SessionSettings::retract_max:
  /// a reading not to be trusted (an offset, a drift) or a probe caught; the arm brakes.
  kContactPersists,
};

constexpr const char* to_string(FaultCause c) {
  switch (c) {
    case FaultCause::kNone: return "none";
    case FaultCause::kInvalidRobotState: return "invalid_robot_state";
    case FaultCause::kKinematics: return "kinematics";
    case FaultCause::kForceLost: return "force_lost";
    case FaultCause::kRobotStateStale: return "robot_state_stale";
    case FaultCause::kRobotStateFrozen: return "robot_state_frozen";
    case FaultCause::kForceHardLimit: return "force_hard_limit";
    case FaultCause::kPerceptionLost: return "perception_lost";
    case FaultCause::kTravelLimit: return "travel_limit";
    case FaultCause::kStopRequested: return "stop_requested";
    case FaultCause::kStalled: return "stalled";
    case FaultCause::kContactPersists: return "contact_persists";
  }
  return "unknown";
}

struct WorkflowSettings {
  /// Home configuration [rad] (Franka's "ready" pose).
  Eigen::Matrix<double, 7, 1> q_home = (Eigen::Matrix<double, 7, 1>() << 0.0, -0.785398163, 0.0, -2.35619449, 0.0,
                                        1.57079633, 0.785398163).finished();
  double return_gain = 1.0;           ///< joint-space gain while returning home [1/s]
  double return_max_qdot = 0.3;       ///< joint speed cap while returning [rad/s]
  double home_tolerance = 0.01;       ///< |q - q_home|_inf that counts as home [rad]
  double fault_force_lost = 0.5;      ///< force reading missing this long in contact -> fault [s]
};

/// What the workflow commands in one cycle.
struct WorkflowOutput {
  ControlOutput<double> control{};  ///< the controller's output (landing and scanning only)
  Status control_status = Status::kOk;
  WorkflowState state = WorkflowState::kHome;
  FaultCause fault = FaultCause::kNone;
  /// Probe-tip velocity in the base frame to stream through a JointSpaceShaper, [v; w]
  /// (libfranka's O_dP_EE with the tip as end effector). Zero unless moving.
  Eigen::Matrix<double, 6, 1> tip_twist_base = Eigen::Matrix<double, 6, 1>::Zero();
  /// Joint velocities of the same command [rad/s] (eq. 5), for joint-velocity control.
  Eigen::Matrix<double, 7, 1> qdot = Eigen::Matrix<double, 7, 1>::Zero();
};

/// The state machine of Fig. 3 around a controller (ProbeController<double> or one with its
/// update / reset / kinematics). Nothing is allocated.
///   home --start--> landing --contact (force law stage)--> scanning --finish--> returning
///   returning --|q - q_home| <= home_tolerance--> home;  landing --finish--> returning
///   landing / scanning / returning --fault--> fault --reset_fault (q and now finite)--> home
/// Faults: q or now not finite (kInvalidRobotState), the controller's kDegenerate (kKinematics),
/// a stale force for fault_force_lost while scanning (kForceLost).
template <class Controller = ProbeController<double>>
class Workflow {
 public:
  WorkflowSettings settings;

  explicit Workflow(const WorkflowSettings& s = WorkflowSettings()) : settings(s) {}

  WorkflowState state() const { return state_; }
  FaultCause fault() const { return fault_; }

  /// Back to home, no fault (the caller resets the controller if it wants to).
  void reset() {
    state_ = WorkflowState::kHome;
    fault_ = FaultCause::kNone;
    force_missing_since_ = std::numeric_limits<double>::quiet_NaN();
  }

  /// A fault the caller detected (e.g. kRobotStateStale: the joint readings stopped coming);
  /// ignored in kHome, where nothing moves, and in kFault.
  void raise_fault(Controller& controller, FaultCause c) {
    if (state_ == WorkflowState::kHome || state_ == WorkflowState::kFault) return;
    enter_fault(controller, c);
  }

  /// One control cycle. `in`: the controller's inputs of this cycle (in.q and in.now are the
  /// robot's joints and the clock); `request`: the operator's. Writes every field of `out`.
  void step(Controller& controller, const ControlInput<double>& in, const WorkflowRequest& request, WorkflowOutput& out) {
    out = WorkflowOutput{};
    advance(controller, in, request);
    switch (state_) {
      case WorkflowState::kLanding:
      case WorkflowState::kScanning: {
        out.control_status = controller.update(in, out.control);
        if (!in.q.allFinite() || !std::isfinite(in.now)) {
          enter_fault(controller, FaultCause::kInvalidRobotState);
        } else if (out.control_status == Status::kDegenerate) {
          enter_fault(controller, FaultCause::kKinematics);
        } else {
          track_force(controller, out.control.flags.force_stale, in.now);
          if (state_ == WorkflowState::kLanding && out.control.stage == ContactStage::kScanning)
            state_ = WorkflowState::kScanning;
        }
        if (state_ == WorkflowState::kLanding || state_ == WorkflowState::kScanning) {
          out.tip_twist_base = out.control.tip_twist_base;
          out.qdot = out.control.qdot;
        }
        break;
      }
      case WorkflowState::kReturning: {
        if (!in.q.allFinite()) {
          enter_fault(controller, FaultCause::kInvalidRobotState);
          break;
        }
        const Eigen::Matrix<double, 7, 1> e = settings.q_home - in.q;
        if (e.cwiseAbs().maxCoeff() <= settings.home_tolerance) {
          state_ = WorkflowState::kHome;
          controller.reset();
          break;
        }
        Eigen::Matrix<double, 7, 1> qd = settings.return_gain * e;
        const double m = qd.cwiseAbs().maxCoeff();
        if (m > settings.return_max_qdot) qd *= settings.return_max_qdot / m;  // keep the direction
        out.qdot = qd;
        Eigen::Matrix<double, 6, 7> J;
        Eigen::Isometry3d T;
        controller.kinematics().jacobian(in.q, J, T);
        out.tip_twist_base = J * qd;  // geometric Jacobian at the tip: [v_tip; w] in the base frame
        break;
      }
      case WorkflowState::kHome:
      case WorkflowState::kFault:
        break;  // no motion
    }
    out.state = state_;
    out.fault = fault_;
  }

 private:
  void advance(Controller& controller, const ControlInput<double>& in, const WorkflowRequest& request) {
    switch (state_) {
      case WorkflowState::kHome:
        if (request.start) {
          controller.reset();
          force_missing_since_ = std::numeric_limits<double>::quiet_NaN();
          state_ = WorkflowState::kLanding;
        }
        break;
      case WorkflowState::kLanding:
      case WorkflowState::kScanning:
        if (request.finish) state_ = WorkflowState::kReturning;
        break;
      case WorkflowState::kFault:
        if (request.reset_fault && in.q.allFinite() && std::isfinite(in.now)) {
          fault_ = FaultCause::kNone;
          controller.reset();
          state_ = WorkflowState::kHome;
        }
        break;
      case WorkflowState::kReturning:
        break;
    }
  }

  void enter_fault(Controller& controller, FaultCause c) {
    state_ = WorkflowState::kFault;
    fault_ = c;
    controller.reset();
  }

  // In contact, a force reading missing for longer than fault_force_lost is a fault.
  void track_force(Controller& controller, bool stale, double now) {
    if (!stale) {
      force_missing_since_ = std::numeric_limits<double>::quiet_NaN();
      return;
    }
    if (!std::isfinite(force_missing_since_)) force_missing_since_ = now;
    if (state_ == WorkflowState::kScanning && now - force_missing_since_ > settings.fault_force_lost)
      enter_fault(controller, FaultCause::kForceLost);
  }

  WorkflowState state_ = WorkflowState::kHome;
  FaultCause fault_ = FaultCause::kNone;
  double force_missing_since_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace asee
