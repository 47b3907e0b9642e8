// SPDX-License-Identifier: MIT
// franka_oracle.hpp on libfranka 0.21.2 (Franka Research 3): rate_limiting.h of that release.
#include <franka/rate_limiting.h>

#include "safety/franka_oracle.hpp"

namespace asee_test::franka_oracle {

const char* version() { return "0.21.2"; }
const char* arm_name() { return "fr3"; }
bool has_rate_limiter() { return true; }
bool has_cartesian_interface() { return true; }

CartesianConstants cartesian_constants() {
  return {franka::kMaxTranslationalVelocity, franka::kMaxTranslationalAcceleration, franka::kMaxTranslationalJerk,
          franka::kMaxRotationalVelocity,    franka::kMaxRotationalAcceleration,    franka::kMaxRotationalJerk};
}

Array6 limit_rate_cartesian(const Array6& cmd, const Array6& last, const Array6& last_acc) {
  return franka::limitRate(franka::kMaxTranslationalVelocity, franka::kMaxTranslationalAcceleration,
                           franka::kMaxTranslationalJerk, franka::kMaxRotationalVelocity,
                           franka::kMaxRotationalAcceleration, franka::kMaxRotationalJerk, cmd, last, last_acc);
}

Array7 limit_rate_joint_velocity(const Array7& upper, const Array7& lower, const Array7& cmd, const Array7& last,
                                 const Array7& last_acc) {
  return franka::limitRate(upper, lower, franka::kMaxJointAcceleration, franka::kMaxJointJerk, cmd, last, last_acc);
}

bool has_velocity_table() { return true; }

// The table is deprecated in 0.21.2 (the robot reports its own limits from system image 5.9.0
// on); it is still the release's FR3 table, so the oracle reads it.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
Array7 upper_velocity_table(const Array7& q) { return franka::computeUpperLimitsJointVelocity(q); }
Array7 lower_velocity_table(const Array7& q) { return franka::computeLowerLimitsJointVelocity(q); }
#pragma GCC diagnostic pop

}  // namespace asee_test::franka_oracle
