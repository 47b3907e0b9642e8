// SPDX-License-Identifier: MIT
// Before the first motion: make the robot's end effector (EE) and stiffness frame (K) the probe
// tip, set the robot's own collision thresholds and the mount's load from the rig file, read one
// state and refuse to start unless it agrees with asee's model of the rig. Network commands: never call this inside a control loop.
#pragma once

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <Eigen/Geometry>
#include <franka/robot.h>

#include "asee/robot/serial_kinematics.hpp"
#include "asee/io/rig_json.hpp"
#include "asee/robot/robot_model.hpp"
#include "asee_franka/robot_state_input.hpp"

namespace asee_franka {

struct StartupSettings {
  /// Largest disagreement between the robot's O_T_EE and asee's forward kinematics with the
  /// probe as end effector: position [m], rotation angle [rad]. Both come from the same
  /// measured q and the same DH table, so a correct setup agrees to rounding; 1 mm / 0.01 rad
  /// only leaves room for an EE entered by hand in Desk.
  double tol_position = 1e-3;
  double tol_rotation = 1e-2;
  /// |F_z| allowed at rest, out of contact [N]: more means the probe and cameras' mass is not
  /// configured (Desk end-effector settings, or Robot::setLoad) and every force reading would
  /// carry that offset.
  double max_rest_force = 1.0;
  /// The robot's own collision reflex on the Cartesian force [N] (all six thresholds), a second
  /// line of defence above asee's force cap (SafetySettings::force_cap, 10 N): twice that.
  double collision_force = 20.0;
  /// The robot's joint torque collision thresholds [Nm] (libfranka's examples' values).
  std::array<double, 7> collision_torque = {20.0, 20.0, 18.0, 18.0, 16.0, 14.0, 12.0};
};

struct StartupReport {
  bool ok = false;
  std::string error;            ///< one line when !ok
  double position_error = 0;    ///< |p_robot - p_asee| [m]
  double rotation_error = 0;    ///< angle of R_robot^T R_asee [rad]
  double rest_force_z = 0;      ///< F_z at rest [N]
  franka::RobotState state{};   ///< the state the checks were made on
};

/// One state from the robot (Robot::read: takes the next state without discarding any).
inline franka::RobotState read_state(franka::Robot& robot) {
  franka::RobotState s;
  robot.read([&s](const franka::RobotState& r) {
    s = r;
    return false;
  });
  return s;
}

/// The robot's and asee's pose of the probe tip at the state's q: errors in `r`.
inline void compare_end_effector(const franka::RobotState& s, const Eigen::Isometry3d& flange_T_probe,
                                 StartupReport& r) {
  const asee::SerialKinematics<double> kin(asee::franka_kinematics(), flange_T_probe);
  Eigen::Isometry3d asee_T;
  kin.forward(joint_positions(s), asee_T);
  const Eigen::Isometry3d robot_T = pose_of(s.O_T_EE);
  r.position_error = (robot_T.translation() - asee_T.translation()).norm();
  r.rotation_error = Eigen::AngleAxisd(robot_T.linear().transpose() * asee_T.linear()).angle();
}

/// Checks a state against the model and the rig (no robot commands): EE pose, joint range,
/// robot mode, force at rest.
inline StartupReport check_startup_state(const franka::RobotState& s, const asee::RobotModel& m,
                                         const Eigen::Isometry3d& flange_T_probe, const StartupSettings& set) {
  StartupReport r;
  r.state = s;
  char b[400];
  compare_end_effector(s, flange_T_probe, r);
  if (!(r.position_error <= set.tol_position && r.rotation_error <= set.tol_rotation)) {
    std::snprintf(b, sizeof b,
                  "the robot's end effector is not asee's probe tip: O_T_EE differs from asee's forward kinematics "
                  "by %.4f m and %.4f rad (allowed %.4f m, %.4f rad); F_T_EE z = %.4f m, flange_T_probe z = %.4f m",
                  r.position_error, r.rotation_error, set.tol_position, set.tol_rotation, s.F_T_EE[14],
                  flange_T_probe.translation().z());
    r.error = b;
    return r;
  }
  for (int i = 0; i < 7; ++i) {
    if (!(s.q[i] > m.q_min[i] && s.q[i] < m.q_max[i])) {
      std::snprintf(b, sizeof b, "joint %d at %.4f rad is outside the %s's range [%.4f, %.4f]", i + 1, s.q[i], m.name,
                    m.q_min[i], m.q_max[i]);
      r.error = b;
      return r;
    }
  }
  if (s.robot_mode != franka::RobotMode::kIdle) {
    std::snprintf(b, sizeof b, "robot mode is %d, not idle: open the brakes, activate FCI, clear any reflex in Desk",
                  static_cast<int>(s.robot_mode));
    r.error = b;
    return r;
  }
  r.rest_force_z = force_along_probe_z(s, probe_R_K(s, flange_T_probe));
  if (!(std::fabs(r.rest_force_z) <= set.max_rest_force)) {
    std::snprintf(b, sizeof b,
                  "force along the probe at rest is %.2f N (allowed %.2f N): set the probe and cameras' mass in Desk "
                  "(or Robot::setLoad) and keep the probe off any surface",
                  r.rest_force_z, set.max_rest_force);
    r.error = b;
    return r;
  }
  r.ok = true;
  return r;
}

/// Configures the robot for the scan and checks it (see the file comment): with the rig's
/// `load`, the mount becomes the robot's payload (Robot::setLoad), so that its weight is not
/// read as a contact force; without it the mount must be set in Desk, and the force at rest is
/// checked either way. libfranka errors (network, a rejected command) propagate as
/// franka::Exception.
inline StartupReport prepare_robot(franka::Robot& robot, const asee::RobotModel& m,
                                   const Eigen::Isometry3d& flange_T_probe, const StartupSettings& set,
                                   const std::optional<asee::io::RigLoad>& load = std::nullopt) {
  const franka::RobotState s0 = read_state(robot);
  std::array<double, 6> force{};
  force.fill(set.collision_force);
  robot.setCollisionBehavior(set.collision_torque, set.collision_torque, force, force);
  robot.setEE(ne_T_ee_for_probe(s0, flange_T_probe));           // EE = probe tip
  robot.setK(column_major_of(Eigen::Isometry3d::Identity()));  // K = EE
  if (load) {
    std::array<double, 9> inertia{};  // column-major
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) inertia[static_cast<std::size_t>(3 * c + r)] = load->inertia(r, c);
    robot.setLoad(load->mass, {load->flange_c_load.x(), load->flange_c_load.y(), load->flange_c_load.z()}, inertia);
  }
  return check_startup_state(read_state(robot), m, flange_T_probe, set);
}

}  // namespace asee_franka
