// SPDX-License-Identifier: MIT
// The imaging workflow of Sec. II-E (Fig. 3): home -> landing -> scanning (normal positioning,
// force control and teleoperation) -> return home; faults drive it into a safe state.
#pragma once

#include <cstdint>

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

/// Operator requests for one frame.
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
};

constexpr const char* to_string(FaultCause c) {
  switch (c) {
    case FaultCause::kNone: return "none";
    case FaultCause::kInvalidRobotState: return "invalid_robot_state";
    case FaultCause::kKinematics: return "kinematics";
    case FaultCause::kForceLost: return "force_lost";
  }
  return "unknown";
}

}  // namespace asee
