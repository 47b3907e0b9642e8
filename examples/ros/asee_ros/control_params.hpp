// SPDX-License-Identifier: MIT
// asee_control_node's parameters: the controller's and the session's settings, each read under
// the key its one description gives it (visit_controller_settings, visit_session_settings;
// docs/settings.md), the rig's flange_T_probe and d~, the arm, the command path, and the node's
// own topics' options. Parameters of the node before ScanSession (rate_hz, joints_timeout, q_home,
// workflow/*) are refused with the setting that replaces them: setting one would do nothing.
#pragma once

#include "asee_ros/params.hpp"

#include <asee/control/command_path.hpp>
#include <asee/control/controller_settings.hpp>
#include <asee/core/asee2_rig.hpp>
#include <asee/pipeline/workflow_settings.hpp>
#include <asee/session/session_settings.hpp>

#include <ros/ros.h>

#include <array>
#include <string>
#include <vector>

namespace asee_ros {

/// Node-level parameters (not library settings).
struct ControlNodeParams {
  bool autostart = false;  ///< request "start" on the first tick (else wait for asee/request)
  std::array<std::string, 7> joint_names = {"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4",
                                            "panda_joint5", "panda_joint6", "panda_joint7"};
  int axis_x = 0, axis_y = 1, axis_twist = 2;  ///< sensor_msgs/Joy axes for x, y, twist [index]
  double joy_timeout = 0.5;                     ///< older joystick input reads as zero [s]
  int state_every = 20;                         ///< asee/state every this many ticks, and on each change [ticks]
  std::string probe_frame = "probe", base_frame = "base";
};

/// Everything from ~params; false after a ROS_ERROR naming the first bad one.
inline bool load_control_params(const ros::NodeHandle& p, asee::ProbeControllerSettings<double>& c,
                                asee::SessionSettings& s, ControlNodeParams& np) {
  bool ok = true;
  auto read = [&](const asee::SettingInfo& info, auto&& field) { ok &= read_setting(p, info, field); };
  asee::visit_controller_settings(c, read);
  asee::visit_session_settings(s, read);
  auto gone = [&](const std::string& key, const char* instead) {
    if (!p.hasParam(key)) return;
    ROS_ERROR("param ~%s: no longer read (the node ticks ScanSession at 1 kHz); %s", key.c_str(), instead);
    ok = false;
  };
  gone("rate_hz", "remove it");
  gone("joints_timeout", "use ~session/q_timeout [s]");
  asee::WorkflowSettings w;
  asee::visit_workflow_settings(w, [&](const asee::SettingInfo& info, auto&&) {
    gone(info.key, "the return goes to the tip's start pose: see the session/* settings");
  });
  ok &= read_transform(p, "flange_T_probe", c.flange_T_probe);
  // The landing threshold d~ of eq. (4) has one source, the rig: the tip's depth in cam1.
  Eigen::Isometry3d cam1_T_probe = asee::asee2::cam1_T_probe<double>();
  ok &= read_transform(p, "cam1_T_probe", cam1_T_probe);
  c.force.d_threshold = cam1_T_probe.translation().z();
  std::string robot = c.robot.name;
  ok &= read_string(p, "robot", robot);
  if (!asee::find_robot_model(robot.c_str(), c.robot)) {
    ROS_ERROR("param ~robot: '%s' is not %s", robot.c_str(), asee::kRobotNames);
    ok = false;
  }
  std::string path = s.path == asee::CommandPath::kJointVelocity ? "joint" : "cartesian";
  ok &= read_string(p, "path", path);
  if (!asee::parse_command_path(path.c_str(), s.path)) {
    ROS_ERROR("param ~path: '%s' is not 'cartesian' or 'joint'", path.c_str());
    ok = false;
  }
  c.path = s.path;
  ok &= read_bool(p, "autostart", np.autostart);
  std::vector<std::string> names(np.joint_names.begin(), np.joint_names.end());
  if (p.hasParam("joint_names") && (!p.getParam("joint_names", names) || names.size() != 7)) {
    ROS_ERROR("param ~joint_names: expected a list of 7 strings");
    ok = false;
  } else {
    for (std::size_t j = 0; j < 7; ++j) np.joint_names[j] = names[j];
  }
  ok &= read_count(p, "joy/axis_x", np.axis_x);
  ok &= read_count(p, "joy/axis_y", np.axis_y);
  ok &= read_count(p, "joy/axis_twist", np.axis_twist);
  ok &= read_real(p, "joy/timeout", np.joy_timeout);
  if (!(np.joy_timeout > 0.0 && np.joy_timeout <= 5.0)) {
    ROS_ERROR("param ~joy/timeout: %g s is not in (0, 5]", np.joy_timeout);
    ok = false;
  }
  ok &= read_count(p, "state_every", np.state_every, 1);
  ok &= read_string(p, "probe_frame", np.probe_frame);
  ok &= read_string(p, "base_frame", np.base_frame);
  if (ok) {
    if (const std::string why = asee::validate_session(s, c); !why.empty()) {
      ROS_ERROR("params: %s", why.c_str());
      ok = false;
    }
  }
  return ok;
}

}  // namespace asee_ros
