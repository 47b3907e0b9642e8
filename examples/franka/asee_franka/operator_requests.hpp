// SPDX-License-Identifier: MIT
// Operator requests from any thread (console, deadman switch, signal handler) to the 1 kHz
// control callback: lock-free flags, set by the operator's side, taken (cleared) by the loop.
#pragma once

#include <atomic>

namespace asee_franka {

struct OperatorRequests {
  std::atomic<bool> start{false};        ///< home -> landing (taken at the next control step)
  std::atomic<bool> finish{false};       ///< landing/scanning -> return home
  std::atomic<bool> reset_fault{false};  ///< fault -> home
  std::atomic<bool> stop{false};         ///< brake to rest now and end the motion (never cleared)
  std::atomic<bool> recover{false};      ///< after a reflex: franka::Robot::automaticErrorRecovery, then a new motion
  static_assert(std::atomic<bool>::is_always_lock_free, "requests may be set from a signal handler");
};

/// Takes a one-shot request: true once per set().
inline bool take(std::atomic<bool>& flag) { return flag.exchange(false, std::memory_order_acq_rel); }

}  // namespace asee_franka
