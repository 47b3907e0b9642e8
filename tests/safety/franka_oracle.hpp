// SPDX-License-Identifier: MIT
// libfranka's own rate limiter as a test oracle, behind one interface for both releases:
// franka_oracle_0_9_2.cpp (Panda, libfranka 0.9.2) and franka_oracle_0_21_2.cpp (FR3,
// libfranka 0.21.2) implement it, each compiled with that release's rate_limiting.h and
// linked with its rate_limiting.cpp from ASEE_VENDOR_DIR. Both releases define the same
// franka::limitRate symbols, so one binary links exactly one of the two. A binary for an arm
// without libfranka (arm_oracle_iiwa14.cpp: KUKA's FRI has no rate limiter) says so through
// has_rate_limiter(), and the arm model then checks the arm's own limits only.
#pragma once

#include <array>
#include <cstring>

namespace asee_test::franka_oracle {

using Array6 = std::array<double, 6>;
using Array7 = std::array<double, 7>;

/// "0.9.2", "0.21.2", or "none" (no libfranka).
const char* version();

/// The arm this binary is for ("panda", "fr3", "iiwa14"): the sweep and the arm-model tests
/// are compiled once and pick their robot from this at run time.
const char* arm_name();

/// False when the arm's interface has no rate limiter to consult (limit_rate_* unused).
bool has_rate_limiter();

/// True when the arm takes a Cartesian velocity command (a Franka's O_dP_EE); the iiwa's FRI
/// takes joint positions only, so its sweep runs the joint path alone.
bool has_cartesian_interface();

/// The release's Cartesian limits as limitRate uses them (rate_limiting.h, kLimitEps and the
/// lost-packet margin included): translational [m/s, m/s^2, m/s^3], rotational [rad/s, ...].
struct CartesianConstants {
  double lin_vel, lin_acc, lin_jerk, rot_vel, rot_acc, rot_jerk;
};
CartesianConstants cartesian_constants();

/// franka::limitRate on a Cartesian velocity command O_dP_EE_c = [v; omega] (base frame),
/// with the release's constants: what Robot::control(..., limit_rate = true) would send.
Array6 limit_rate_cartesian(const Array6& O_dP_EE_c, const Array6& last_O_dP_EE_c, const Array6& last_O_ddP_EE_c);

/// franka::limitRate on a joint velocity command [rad/s]. 0.9.2: its constant
/// kMaxJointVelocity / kMaxJointAcceleration / kMaxJointJerk (upper, lower unused).
/// 0.21.2: its kMaxJointAcceleration / kMaxJointJerk with the given position-dependent
/// bounds upper >= 0 >= lower [rad/s].
Array7 limit_rate_joint_velocity(const Array7& upper, const Array7& lower, const Array7& dq_c, const Array7& last_dq_c,
                                 const Array7& last_ddq_c);

/// True when the release ships a position-dependent joint velocity table (0.21.2's
/// computeUpperLimitsJointVelocity / computeLowerLimitsJointVelocity, FR3).
bool has_velocity_table();
/// That table at q [rad/s] (tolerance included, as libfranka returns it); +-inf without one.
Array7 upper_velocity_table(const Array7& q);
Array7 lower_velocity_table(const Array7& q);

}  // namespace asee_test::franka_oracle
