// SPDX-License-Identifier: MIT
// The two arms asee drives: Franka Emika Panda (FER) and Franka Research 3 (FR3). Both share
// the Panda's DH table (control/panda_kinematics.hpp); they differ in their limits. Every
// limit the robot checks on a command is here, so the controller and the 1 kHz shaper can
// keep the command inside them (the robot's own reflexes stop a scan mid-way).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace asee {

enum class RobotKind : std::uint8_t {
  kPanda = 0,  ///< Franka Emika Panda (FER, system 4.x, libfranka <= 0.9)
  kFr3,        ///< Franka Research 3 (libfranka >= 0.10)
};

/// Limits of the end effector's Cartesian velocity command (libfranka O_dP_EE), norms of the
/// translational and rotational parts.
struct CartesianLimits {
  double max_lin_vel = 0;   ///< [m/s]
  double max_lin_acc = 0;   ///< [m/s^2]
  double max_lin_jerk = 0;  ///< [m/s^3]
  double max_rot_vel = 0;   ///< [rad/s]
  double max_rot_acc = 0;   ///< [rad/s^2]
  double max_rot_jerk = 0;  ///< [rad/s^3]
};

/// One arm's limits. Joint velocity bounds may depend on the joint position (FR3):
///   upper(q) = min(qdot_max, max(0, -qdot_offset + sqrt(max(0, 2 qddot_dec (q_max - q)))))
///   lower(q) = max(-qdot_max, min(0, qdot_offset - sqrt(max(0, 2 qddot_dec (q - q_min)))))
/// (Franka's FR3 data sheet). With position_dependent_velocity false they are +-qdot_max.
struct RobotModel {
  RobotKind kind = RobotKind::kPanda;
  const char* name = "panda";
  std::array<double, 7> q_min{};       ///< [rad]
  std::array<double, 7> q_max{};       ///< [rad]
  std::array<double, 7> qdot_max{};    ///< [rad/s]
  std::array<double, 7> qddot_max{};   ///< [rad/s^2]
  std::array<double, 7> qdddot_max{};  ///< [rad/s^3]
  bool position_dependent_velocity = false;
  std::array<double, 7> qdot_offset{};  ///< [rad/s] (FR3 only)
  std::array<double, 7> qddot_dec{};    ///< [rad/s^2] (FR3 only)
  CartesianLimits cartesian{};

  /// Largest joint velocity the robot accepts at position q of joint i [rad/s] (>= 0).
  double qdot_upper(int i, double q) const {
    if (!position_dependent_velocity) return qdot_max[i];
    const double r = -qdot_offset[i] + std::sqrt(std::fmax(0.0, 2.0 * qddot_dec[i] * (q_max[i] - q)));
    return std::fmin(qdot_max[i], std::fmax(0.0, r));
  }
  /// Smallest joint velocity the robot accepts at position q of joint i [rad/s] (<= 0).
  double qdot_lower(int i, double q) const {
    if (!position_dependent_velocity) return -qdot_max[i];
    const double r = qdot_offset[i] - std::sqrt(std::fmax(0.0, 2.0 * qddot_dec[i] * (q - q_min[i])));
    return std::fmax(-qdot_max[i], std::fmin(0.0, r));
  }
};

/// Franka Emika Panda. Joint position limits: the Panda data sheet. Joint velocity,
/// acceleration and jerk: libfranka 0.9.2 rate_limiting.h (before its kLimitEps margins).
/// Cartesian: the data sheet's 1.7 m/s (libfranka 0.9.2 allows 2.0), 13 m/s^2, 6500 m/s^3;
/// 2.5 rad/s, 25 rad/s^2, 12500 rad/s^3.
inline RobotModel panda_model() {
  RobotModel m;
  m.kind = RobotKind::kPanda;
  m.name = "panda";
  m.q_min = {-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973};
  m.q_max = {2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973};
  m.qdot_max = {2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100};
  m.qddot_max = {15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0};
  m.qdddot_max = {7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0};
  m.position_dependent_velocity = false;
  m.cartesian = {1.7, 13.0, 6500.0, 2.5, 25.0, 12500.0};
  return m;
}

/// Franka Research 3. Joint velocity bounds: the position-dependent formula above with the
/// constants of libfranka 0.21.2's computeUpper/LowerLimitsJointVelocity (rate_limiting.h,
/// Franka's implementation of the FR3 data sheet's limits): q_max / q_min are the positions in
/// that formula, qdot_offset and qddot_dec its offsets and decelerations. The upper bound
/// reaches zero at q_max - offset^2 / (2 qddot_dec) (joint 1: 2.7426 rad), and the joint guard
/// stops limit_margin (0.05 rad) inside q_min / q_max, before that.
/// Joint acceleration 10 rad/s^2 and jerk 5000 rad/s^3, Cartesian 3.0 m/s, 9 m/s^2,
/// 4500 m/s^3; 2.5 rad/s, 17 rad/s^2, 8500 rad/s^3: libfranka 0.21.2 rate_limiting.h.
inline RobotModel fr3_model() {
  RobotModel m;
  m.kind = RobotKind::kFr3;
  m.name = "fr3";
  m.q_min = {-2.7501, -1.7918, -2.9065, -3.0481, -2.8101, 0.54092, -3.0196};
  m.q_max = {2.7501, 1.7918, 2.9065, -0.1458, 2.8101, 4.5205, 3.0196};
  m.qdot_max = {2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26};
  m.qddot_max = {10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0};
  m.qdddot_max = {5000.0, 5000.0, 5000.0, 5000.0, 5000.0, 5000.0, 5000.0};
  m.position_dependent_velocity = true;
  m.qdot_offset = {0.30, 0.20, 0.20, 0.30, 0.35, 0.35, 0.35};
  m.qddot_dec = {6.0, 2.585, 3.5, 4.0, 17.0, 5.5, 17.0};
  m.cartesian = {3.0, 9.0, 4500.0, 2.5, 17.0, 8500.0};
  return m;
}

inline RobotModel robot_model(RobotKind k) { return k == RobotKind::kFr3 ? fr3_model() : panda_model(); }

constexpr const char* to_string(RobotKind k) { return k == RobotKind::kFr3 ? "fr3" : "panda"; }

/// "panda" or "fr3" to a RobotKind; false (k unchanged) for anything else.
inline bool parse_robot_kind(const char* s, RobotKind& k) {
  if (s == nullptr) return false;
  if (std::strcmp(s, "panda") == 0) {
    k = RobotKind::kPanda;
    return true;
  }
  if (std::strcmp(s, "fr3") == 0) {
    k = RobotKind::kFr3;
    return true;
  }
  return false;
}

}  // namespace asee
