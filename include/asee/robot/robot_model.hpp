// SPDX-License-Identifier: MIT
// One description of an arm: its kinematics (robot/arm_kinematics.hpp) and every limit the
// robot checks on a command, so that the controller, the joint guard and the 1 kHz shaper keep
// the command inside them (the robot's own reflexes stop a scan mid-way). Three are built in:
// the Franka Emika Panda (FER), the Franka Research 3 (FR3) and the KUKA LBR iiwa 14 R820. An
// arm of your own is one more RobotModel value: nothing in the library needs editing
// (docs/control.md, "Another arm").
#pragma once

#include <array>
#include <cmath>
#include <cstring>
#include <string>

#include "asee/core/constants.hpp"
#include "asee/robot/arm_kinematics.hpp"

namespace asee {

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

/// One arm: its kinematics and its limits. Joint velocity bounds may depend on the joint
/// position (FR3):
///   upper(q) = min(qdot_max, max(0, -qdot_offset + sqrt(max(0, 2 qddot_dec (q_max - q)))))
///   lower(q) = max(-qdot_max, min(0, qdot_offset - sqrt(max(0, 2 qddot_dec (q - q_min)))))
/// (Franka's FR3 data sheet). With position_dependent_velocity false they are +-qdot_max.
struct RobotModel {
  const char* name = "";               ///< a static string: the model is copied into real-time code
  ArmKinematics kinematics{};          ///< base to flange (the tool is flange_T_probe, the rig's)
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

/// Franka's modified DH table (FCI documentation, "Robot and interface specifications",
/// Denavit-Hartenberg parameters; the Panda and the FR3 share it), flange 0.107 m along
/// joint 7's z.
inline ArmKinematics franka_kinematics() {
  constexpr double h = kPi<double> / 2;
  return dh_kinematics(DhConvention::kModified,
                       {{{0, 0.333, 0, 0},
                         {0, 0, -h, 0},
                         {0, 0.316, h, 0},
                         {0.0825, 0, h, 0},
                         {-0.0825, 0.384, -h, 0},
                         {0, 0, h, 0},
                         {0.088, 0, h, 0}}},
                       detail::trans(0, 0, 0.107));
}

/// Franka Emika Panda. Joint position limits: the Panda data sheet. Joint velocity,
/// acceleration and jerk: libfranka 0.9.2 rate_limiting.h (before its kLimitEps margins).
/// Cartesian: the data sheet's 1.7 m/s (libfranka 0.9.2 allows 2.0), 13 m/s^2, 6500 m/s^3;
/// 2.5 rad/s, 25 rad/s^2, 12500 rad/s^3.
inline RobotModel panda_model() {
  RobotModel m;
  m.name = "panda";
  m.kinematics = franka_kinematics();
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
  m.name = "fr3";
  m.kinematics = franka_kinematics();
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

/// KUKA LBR iiwa 14 R820, to its flange, 0.126 m past joint 6 (a media flange's length goes into
/// flange_T_probe). Classic DH: d = 0.36, 0, 0.42, 0, 0.40, 0, 0.126 m, a = 0, alpha = -90, 90, 90, -90, -90, 90,
/// 0 deg: the link lengths of KUKA's "LBR iiwa 7 R800, LBR iiwa 14 R820" specification, with
/// the joint senses of KUKA's CAD-derived URDF (iiwa_stack, Drake's iiwa14_no_collision.urdf;
/// tests/control/kinematics_test.cpp checks the two agree). Position limits +-170, 120, 170,
/// 120, 170, 120, 175 deg and speeds 85, 85, 100, 75, 130, 135, 135 deg/s: the same
/// specification. KUKA publishes no joint acceleration or jerk limits: the accelerations are
/// the measured ones Drake's URDF carries (8.57 ... 15.72 rad/s^2, C. Larsen, Chalmers 2019),
/// the jerks 500 /s times them (the Franka's ratio). Nor Cartesian limits for FRI: asee's own,
/// 1.0 m/s, 5 m/s^2, 2500 m/s^3, 2.5 rad/s, 10 rad/s^2, 5000 rad/s^3. FRI streams joint
/// positions, so the iiwa takes the joint path (the shaper's joint velocity, integrated).
inline RobotModel iiwa14_model() {
  constexpr double h = kPi<double> / 2, deg = kPi<double> / 180;
  RobotModel m;
  m.name = "iiwa14";
  m.kinematics = dh_kinematics(DhConvention::kStandard,
                               {{{0, 0.36, -h, 0},
                                 {0, 0, h, 0},
                                 {0, 0.42, h, 0},
                                 {0, 0, -h, 0},
                                 {0, 0.40, -h, 0},
                                 {0, 0, h, 0},
                                 {0, 0.126, 0, 0}}});
  const double lim[7] = {170, 120, 170, 120, 170, 120, 175};
  const double vel[7] = {85, 85, 100, 75, 130, 135, 135};
  const double acc[7] = {8.57, 8.57, 8.74, 11.36, 12.23, 15.72, 15.72};
  for (int i = 0; i < 7; ++i) {
    m.q_max[i] = lim[i] * deg;
    m.q_min[i] = -m.q_max[i];
    m.qdot_max[i] = vel[i] * deg;
    m.qddot_max[i] = acc[i];
    m.qdddot_max[i] = 500.0 * acc[i];
  }
  m.position_dependent_velocity = false;
  m.cartesian = {1.0, 5.0, 2500.0, 2.5, 10.0, 5000.0};
  return m;
}

/// The built-in arms' names, for messages: "'panda', 'fr3' or 'iiwa14'".
constexpr const char* kRobotNames = "'panda', 'fr3' or 'iiwa14'";

/// The built-in arm called `name` into m; false (m unchanged) for any other name.
inline bool find_robot_model(const char* name, RobotModel& m) {
  if (name == nullptr) return false;
  if (std::strcmp(name, "panda") == 0) {
    m = panda_model();
  } else if (std::strcmp(name, "fr3") == 0) {
    m = fr3_model();
  } else if (std::strcmp(name, "iiwa14") == 0) {
    m = iiwa14_model();
  } else {
    return false;
  }
  return true;
}

/// "" when the model can drive an arm: a name, finite kinematics, q_min < q_max, and positive
/// finite speed, acceleration, jerk and Cartesian limits; else one line saying what is not.
/// Builds a string only on failure.
inline std::string validate(const RobotModel& m) {
  if (m.name == nullptr || *m.name == '\0') return "robot: the model needs a name";
  const auto fail = [&m](const std::string& what) { return std::string("robot ") + m.name + ": " + what; };
  if (const char* k = kinematics_problem(m.kinematics); *k) return fail(k);
  const auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  for (int i = 0; i < 7; ++i) {
    const auto joint = [&](const char* what) { return fail("joint " + std::to_string(i + 1) + " " + what); };
    if (!(std::isfinite(m.q_min[i]) && std::isfinite(m.q_max[i]) && m.q_min[i] < m.q_max[i]))
      return joint("needs finite q_min < q_max [rad]");
    if (!(pos(m.qdot_max[i]) && pos(m.qddot_max[i]) && pos(m.qdddot_max[i])))
      return joint("needs positive finite speed, acceleration and jerk limits");
    if (m.position_dependent_velocity && !(std::isfinite(m.qdot_offset[i]) && m.qdot_offset[i] >= 0.0 && pos(m.qddot_dec[i])))
      return joint("needs a finite qdot_offset >= 0 and a positive qddot_dec");
  }
  const CartesianLimits& c = m.cartesian;
  if (!(pos(c.max_lin_vel) && pos(c.max_lin_acc) && pos(c.max_lin_jerk) && pos(c.max_rot_vel) && pos(c.max_rot_acc) &&
        pos(c.max_rot_jerk)))
    return fail("needs positive finite Cartesian limits");
  return {};
}

}  // namespace asee
