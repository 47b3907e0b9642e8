// SPDX-License-Identifier: MIT
// franka_oracle.hpp on libfranka 0.9.2 (Franka Emika Panda): rate_limiting.h of that release.
#include <limits>

#include <franka/rate_limiting.h>

#include "safety/franka_oracle.hpp"

namespace asee_test::franka_oracle {

const char* version() { return "0.9.2"; }
const char* arm_name() { return "panda"; }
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

Array7 limit_rate_joint_velocity(const Array7& /*upper*/, const Array7& /*lower*/, const Array7& cmd, const Array7& last,
                                 const Array7& last_acc) {
  return franka::limitRate(franka::kMaxJointVelocity, franka::kMaxJointAcceleration, franka::kMaxJointJerk, cmd, last,
                           last_acc);
}

bool has_velocity_table() { return false; }

Array7 upper_velocity_table(const Array7& /*q*/) {
  Array7 a;
  a.fill(std::numeric_limits<double>::infinity());
  return a;
}

Array7 lower_velocity_table(const Array7& /*q*/) {
  Array7 a;
  a.fill(-std::numeric_limits<double>::infinity());
  return a;
}

}  // namespace asee_test::franka_oracle
