// SPDX-License-Identifier: MIT
// Status codes returned by every per-frame and control call. No call in the loop throws;
// each returns one of these.
//
// The contract, in the same words as docs/safety.md:
// - Perception (a normal estimate, a stage's output): use it only when the status is kOk.
// - Control (ProbeController::update, Pipeline::step, JointSpaceShaper::step): the command
//   that comes back is always the one to send, whatever the status. The status says why it
//   is what it is:
//     kOk               the full command of the laws;
//     kForceCapExceeded a retraction along -z at the retract speed, orientation paused;
//     kForceStale       v_z = 0, the rest live;
//     kWatchdogTimeout  omega_x = omega_y = 0 (orientation held), force and teleop live;
//     kNearSingular     the whole twist slowed in proportion to sigma_min (zero at the stop);
//     kJointLimit       the task stopped where it would push a joint past its soft limit;
//     kNonFiniteInput / kInvalidArgument / kDegenerate  zero (no motion);
//     kFault            ScanSession only: the fault's own safe motion (off the skin, or braking
//                       to rest), until the operator resets it;
//   several conditions can hold at once: the flags of the output list every one.
#pragma once

#include <cstdint>

namespace asee {

enum class Status : std::uint8_t {
  kOk = 0,            ///< the output is valid
  kEmptyInput,        ///< the input held no points, or no finite point
  kNonFiniteInput,    ///< an input value was NaN or Inf
  kInvalidArgument,   ///< a setting or argument is outside its domain (dt <= 0, window 0, ...)
  kTooFewPoints,      ///< fewer points than the stage's minimum
  kEmptyRoi,          ///< no point fell in the region of interest under the probe tip
  kDegenerate,        ///< geometry is degenerate (collinear neighbours, rank-deficient input)
  kCapacityExceeded,  ///< more points than the preallocated capacity; the input was truncated
  kWatchdogTimeout,   ///< no valid normal for longer than the watchdog timeout; orientation held
  kForceStale,        ///< the force reading is older than its timeout; z motion stopped
  kForceCapExceeded,  ///< the measured force is above the cap; the command retracts along -z
  kNearSingular,      ///< Jacobian close to singular; the command slowed (or stopped)
  kNotInitialized,    ///< a filter or law has no state yet (e.g. moving average with no sample)
  kTooFewSamples,     ///< fewer samples (poses, time samples, values) than the method's minimum
  kJointLimit,        ///< a joint at (or braking toward) its soft position limit holds the command back
  kFault,             ///< the scan session is in a fault state (its FaultCause says which); safe motion only
  kUncertain,         ///< the estimate's stated uncertainty is above its limit; not to be used
};

/// The last enumerator: statuses are the values 0 .. kLastStatus.
constexpr Status kLastStatus = Status::kUncertain;

/// Short, stable, lower-case name of a status ("ok", "empty_roi", ...).
constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::kOk: return "ok";
    case Status::kEmptyInput: return "empty_input";
    case Status::kNonFiniteInput: return "non_finite_input";
    case Status::kInvalidArgument: return "invalid_argument";
    case Status::kTooFewPoints: return "too_few_points";
    case Status::kEmptyRoi: return "empty_roi";
    case Status::kDegenerate: return "degenerate";
    case Status::kCapacityExceeded: return "capacity_exceeded";
    case Status::kWatchdogTimeout: return "watchdog_timeout";
    case Status::kForceStale: return "force_stale";
    case Status::kForceCapExceeded: return "force_cap_exceeded";
    case Status::kNearSingular: return "near_singular";
    case Status::kNotInitialized: return "not_initialized";
    case Status::kTooFewSamples: return "too_few_samples";
    case Status::kJointLimit: return "joint_limit";
    case Status::kFault: return "fault";
    case Status::kUncertain: return "uncertain";
  }
  return "unknown";
}

/// True when the status allows the output to be used.
constexpr bool ok(Status s) noexcept { return s == Status::kOk; }

}  // namespace asee
