// SPDX-License-Identifier: MIT
// franka_oracle.hpp for the KUKA LBR iiwa 14 R820: no libfranka. FRI streams joint positions
// and has no rate limiter to consult, so the arm model checks the arm's own limits only.
#include <limits>

#include "safety/franka_oracle.hpp"

namespace asee_test::franka_oracle {

const char* version() { return "none"; }
const char* arm_name() { return "iiwa14"; }
bool has_rate_limiter() { return false; }
bool has_cartesian_interface() { return false; }

// Never consulted (has_rate_limiter() is false): the command passes unchanged.
CartesianConstants cartesian_constants() { return {0, 0, 0, 0, 0, 0}; }
Array6 limit_rate_cartesian(const Array6& cmd, const Array6&, const Array6&) { return cmd; }
Array7 limit_rate_joint_velocity(const Array7&, const Array7&, const Array7& cmd, const Array7&, const Array7&) {
  return cmd;
}

bool has_velocity_table() { return false; }
Array7 upper_velocity_table(const Array7&) {
  Array7 a;
  a.fill(std::numeric_limits<double>::infinity());
  return a;
}
Array7 lower_velocity_table(const Array7&) {
  Array7 a;
  a.fill(-std::numeric_limits<double>::infinity());
  return a;
}

}  // namespace asee_test::franka_oracle
