// SPDX-License-Identifier: MIT
// asee_control_node: the paper's control half (Sec. II-C to II-E) on ROS. Runs the workflow of
// Fig. 3 (asee::Workflow: home, landing, scanning, return home, fault) around
// asee::ProbeController<double> at ~rate_hz [Hz] on the latest normal (asee/normal_probe), its
// status (asee/normal_status), min(d_z) (asee/near_dz [m]), the tip wrench (wrench: force.z along
// probe z [N], > 0 pressing), the joystick (joy: axes -> x, y, twist), the joint positions
// (joint_states, else ~q_home) and the operator's requests (asee/request: "start", "finish",
// "reset_fault"; ~autostart sends "start" itself), and publishes the body twist
// (asee/twist_body), the tip twist in the base frame (asee/tip_twist_base), joint velocities
// (asee/joint_velocities [rad/s]) and the state (asee/state). Twists are linear first,
// [v; omega] [m/s; rad/s]. At home and in a fault every command is zero.
#include "asee_ros/params.hpp"

#include <asee/control/controller_settings.hpp>
#include <asee/control/probe_controller.hpp>
#include <asee/core/asee2_rig.hpp>
#include <asee/pipeline/workflow.hpp>
#include <asee/pipeline/workflow_settings.hpp>

#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace {

using asee_ros::read_bool;
using asee_ros::read_count;
using asee_ros::read_real;
using asee_ros::read_string;
using asee_ros::read_transform;
using Settings = asee::ProbeControllerSettings<double>;

/// Node-level parameters (not library settings).
struct NodeParams {
  double rate_hz = 30.0;  ///< control rate [Hz]
  bool autostart = false;  ///< request "start" on the first cycle (else wait for asee/request)
  std::vector<std::string> joint_names = {"panda_joint1", "panda_joint2", "panda_joint3", "panda_joint4",
                                          "panda_joint5", "panda_joint6", "panda_joint7"};
  int axis_x = 0, axis_y = 1, axis_twist = 2;  ///< sensor_msgs/Joy axes for x, y, twist [index]
  double joy_timeout = 0.5;  ///< older joystick input reads as zero [s]
  /// joint_states older than this while the arm moves: fault robot_state_stale [s] (Franka's
  /// state publisher runs at up to 1 kHz; three control frames at 30 Hz).
  double joints_timeout = 0.1;
  std::string probe_frame = "probe", base_frame = "base";
};

/// Library settings from ~params, named as their description names them (docs/settings.md).
bool load(const ros::NodeHandle& p, Settings& s, asee::WorkflowSettings& w, NodeParams& np) {
  bool ok = true;
  auto read = [&](const asee::SettingInfo& info, auto&& field) { ok &= asee_ros::read_setting(p, info, field); };
  asee::visit_controller_settings(s, read);
  asee::visit_workflow_settings(w, read);  // q_home: also the joint positions until the first joint_states
  ok &= read_transform(p, "flange_T_probe", s.flange_T_probe);
  // The landing threshold d~ of eq. (4) has one source, the rig: the tip's depth in cam1.
  Eigen::Isometry3d cam1_T_probe = asee::asee2::cam1_T_probe<double>();
  ok &= read_transform(p, "cam1_T_probe", cam1_T_probe);
  s.force.d_threshold = cam1_T_probe.translation().z();
  std::string robot = s.robot.name;
  ok &= read_string(p, "robot", robot);
  if (!asee::find_robot_model(robot.c_str(), s.robot)) {
    ROS_ERROR("param ~robot: '%s' is not %s", robot.c_str(), asee::kRobotNames);
    ok = false;
  }
  ok &= read_real(p, "rate_hz", np.rate_hz);
  if (!(np.rate_hz > 0.0 && np.rate_hz <= 1000.0)) {
    ROS_ERROR("param ~rate_hz: %g is not in (0, 1000]", np.rate_hz);
    ok = false;
  }
  ok &= read_bool(p, "autostart", np.autostart);
  if (p.hasParam("joint_names") && (!p.getParam("joint_names", np.joint_names) || np.joint_names.size() != 7)) {
    ROS_ERROR("param ~joint_names: expected a list of 7 strings");
    ok = false;
  }
  ok &= read_count(p, "joy/axis_x", np.axis_x);
  ok &= read_count(p, "joy/axis_y", np.axis_y);
  ok &= read_count(p, "joy/axis_twist", np.axis_twist);
  ok &= read_real(p, "joy/timeout", np.joy_timeout);
  ok &= read_real(p, "joints_timeout", np.joints_timeout);
  ok &= read_string(p, "probe_frame", np.probe_frame);
  ok &= read_string(p, "base_frame", np.base_frame);
  return ok;
}

double stamp_or_now(const ros::Time& stamp) { return stamp.isZero() ? ros::Time::now().toSec() : stamp.toSec(); }

class ControlNode {
 public:
  ControlNode(ros::NodeHandle& nh, const Settings& s, const asee::WorkflowSettings& w, const NodeParams& np)
      : np_(np), workflow_(w) {
    controller_.configure(s);  // validated in main()
    settings_ = s;
    in_.q = w.q_home;
    request_.start = np_.autostart;
    sub_normal_ = nh.subscribe("asee/normal_probe", 5, &ControlNode::on_normal, this);
    sub_status_ = nh.subscribe("asee/normal_status", 5, &ControlNode::on_status, this);
    sub_near_dz_ = nh.subscribe("asee/near_dz", 5, &ControlNode::on_near_dz, this);
    sub_wrench_ = nh.subscribe("wrench", 5, &ControlNode::on_wrench, this);
    sub_joy_ = nh.subscribe("joy", 5, &ControlNode::on_joy, this);
    sub_joints_ = nh.subscribe("joint_states", 5, &ControlNode::on_joints, this);
    sub_request_ = nh.subscribe("asee/request", 10, &ControlNode::on_request, this);
    pub_twist_body_ = nh.advertise<geometry_msgs::TwistStamped>("asee/twist_body", 5);
    pub_tip_twist_base_ = nh.advertise<geometry_msgs::TwistStamped>("asee/tip_twist_base", 5);
    pub_qdot_ = nh.advertise<std_msgs::Float64MultiArray>("asee/joint_velocities", 5);
    pub_state_ = nh.advertise<std_msgs::String>("asee/state", 5);
    timer_ = nh.createTimer(ros::Duration(1.0 / np_.rate_hz), &ControlNode::on_tick, this);
  }

 private:
  void on_normal(const geometry_msgs::Vector3StampedConstPtr& m) {
    in_.normal_probe = Eigen::Vector3d(m->vector.x, m->vector.y, m->vector.z);
    in_.normal_time = stamp_or_now(m->header.stamp);
    // The controller itself refuses a zero or non-finite normal, whatever this flag says.
    in_.normal_valid = true;
  }
  // A failed estimate invalidates the held normal until the next one (the watchdog then holds
  // the orientation if failures persist).
  void on_status(const std_msgs::StringConstPtr& m) {
    perception_status_ = m->data;
    if (m->data != "ok") in_.normal_valid = false;
  }
  void on_near_dz(const std_msgs::Float64ConstPtr& m) {
    near_dz_ = m->data;
    near_dz_received_ = ros::Time::now().toSec();
  }
  void on_wrench(const geometry_msgs::WrenchStampedConstPtr& m) {
    in_.force_z = m->wrench.force.z;
    in_.force_time = stamp_or_now(m->header.stamp);
  }
  void on_joy(const sensor_msgs::JoyConstPtr& m) {
    auto axis = [&m](int i) { return i < static_cast<int>(m->axes.size()) ? static_cast<double>(m->axes[i]) : 0.0; };
    joy_.x = axis(np_.axis_x);
    joy_.y = axis(np_.axis_y);
    joy_.twist = axis(np_.axis_twist);
    joy_time_ = stamp_or_now(m->header.stamp);
  }
  // Requests hold until the next cycle, which consumes them.
  void on_request(const std_msgs::StringConstPtr& m) {
    if (m->data == "start") {
      request_.start = true;
    } else if (m->data == "finish") {
      request_.finish = true;
    } else if (m->data == "reset_fault") {
      request_.reset_fault = true;
    } else {
      ROS_WARN("asee/request: '%s' is not start, finish or reset_fault; ignored", m->data.c_str());
    }
  }
  // Positions by joint name when names are given, else the first 7 in order.
  void on_joints(const sensor_msgs::JointStateConstPtr& m) {
    Eigen::Matrix<double, 7, 1> q = in_.q;
    if (!m->name.empty()) {
      int found = 0;
      for (std::size_t j = 0; j < 7; ++j) {
        for (std::size_t k = 0; k < m->name.size() && k < m->position.size(); ++k) {
          if (m->name[k] == np_.joint_names[j]) {
            q(static_cast<int>(j)) = m->position[k];
            ++found;
            break;
          }
        }
      }
      if (found != 7) {
        ROS_WARN_THROTTLE(5.0, "joint_states: %d of the 7 ~joint_names found; message ignored", found);
        return;
      }
    } else if (m->position.size() >= 7) {
      for (int j = 0; j < 7; ++j) q(j) = m->position[static_cast<std::size_t>(j)];
    } else {
      ROS_WARN_THROTTLE(5.0, "joint_states: fewer than 7 positions and no names; message ignored");
      return;
    }
    in_.q = q;
    joints_time_ = stamp_or_now(m->header.stamp);
  }

  void on_tick(const ros::TimerEvent& e) {
    const double nominal = 1.0 / np_.rate_hz;
    double dt = e.last_real.isZero() ? nominal : (e.current_real - e.last_real).toSec();
    if (!(dt > 0.0 && dt < 10.0 * nominal)) dt = nominal;  // first tick or a stall: nominal interval
    const double now = ros::Time::now().toSec();
    in_.now = now;
    in_.dt = dt;
    const double age_dz = now - near_dz_received_;
    // min(d_z) older than the normal watchdog is unavailable (NaN): landing then holds z.
    const bool dz_fresh = age_dz >= 0.0 && age_dz <= settings_.safety.normal_timeout;
    in_.near_dz = dz_fresh ? near_dz_ : std::numeric_limits<double>::quiet_NaN();
    const double age_joy = now - joy_time_;
    in_.joystick = (age_joy >= 0.0 && age_joy <= np_.joy_timeout) ? joy_ : asee::JoystickAxes<double>{};
    // Joints that are old (or never came: q_home stands in) may not steer a motion.
    const double age_q = now - joints_time_;
    if (workflow_.state() != asee::WorkflowState::kHome && workflow_.state() != asee::WorkflowState::kFault &&
        !(age_q >= 0.0 && age_q <= np_.joints_timeout)) {
      workflow_.raise_fault(controller_, asee::FaultCause::kRobotStateStale);
    }
    workflow_.step(controller_, in_, request_, wf_);
    request_ = asee::WorkflowRequest{};
    publish();
  }

  void publish() {
    const ros::Time t = ros::Time::now();
    auto twist = [&t](const Eigen::Matrix<double, 6, 1>& v, const std::string& frame) {
      geometry_msgs::TwistStamped m;
      m.header.stamp = t;
      m.header.frame_id = frame;
      m.twist.linear.x = v(0);
      m.twist.linear.y = v(1);
      m.twist.linear.z = v(2);
      m.twist.angular.x = v(3);
      m.twist.angular.y = v(4);
      m.twist.angular.z = v(5);
      return m;
    };
    // The body twist is the controller's while landing and scanning; zero otherwise (the
    // return home is a joint motion: asee/joint_velocities, and its tip twist in asee/tip_twist_base).
    const bool controlling = wf_.state == asee::WorkflowState::kLanding || wf_.state == asee::WorkflowState::kScanning;
    pub_twist_body_.publish(twist(controlling ? wf_.control.twist_body : Eigen::Matrix<double, 6, 1>::Zero(),
                                   np_.probe_frame));
    pub_tip_twist_base_.publish(twist(wf_.tip_twist_base, np_.base_frame));
    std_msgs::Float64MultiArray q;
    q.data.assign(wf_.qdot.data(), wf_.qdot.data() + 7);
    pub_qdot_.publish(q);
    std_msgs::String s;
    s.data = state_string();
    pub_state_.publish(s);
  }

  // "<workflow state> status=<controller status> fault=<cause> perception=<normal status>
  // flags=<a,b|none>"; status and flags are the controller's of this cycle (ok / none when it
  // did not run: home, returning, fault).
  std::string state_string() const {
    std::string s = asee::to_string(wf_.state);
    s += " status=";
    s += asee::to_string(wf_.control_status);
    s += " fault=";
    s += asee::to_string(wf_.fault);
    s += " perception=" + (perception_status_.empty() ? std::string("none") : perception_status_);
    std::string f;
    const asee::ControlFlags& fl = wf_.control.flags;
    auto add = [&f](bool on, const char* name) {
      if (!on) return;
      if (!f.empty()) f += ',';
      f += name;
    };
    add(fl.watchdog, "watchdog");
    add(fl.force_stale, "force_stale");
    add(fl.force_cap, "force_cap");
    add(fl.saturated, "saturated");
    add(fl.near_singular, "near_singular");
    add(fl.joint_limit, "joint_limit");
    add(fl.invalid_input, "invalid_input");
    add(fl.tare_rejected, "tare_rejected");
    s += " flags=" + (f.empty() ? std::string("none") : f);
    return s;
  }

  NodeParams np_;
  Settings settings_;
  asee::ProbeController<double> controller_;
  double joints_time_ = -std::numeric_limits<double>::infinity();  // stamp of the last joint_states [s]
  asee::Workflow<> workflow_;
  asee::WorkflowRequest request_{};
  asee::WorkflowOutput wf_{};
  asee::ControlInput<double> in_;
  asee::JoystickAxes<double> joy_{};
  double joy_time_ = -std::numeric_limits<double>::infinity();
  double near_dz_ = std::numeric_limits<double>::quiet_NaN();
  double near_dz_received_ = -std::numeric_limits<double>::infinity();
  std::string perception_status_;
  ros::Subscriber sub_normal_, sub_status_, sub_near_dz_, sub_wrench_, sub_joy_, sub_joints_, sub_request_;
  ros::Publisher pub_twist_body_, pub_tip_twist_base_, pub_qdot_, pub_state_;
  ros::Timer timer_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "asee_control_node");
  ros::NodeHandle nh, pnh("~");
  Settings s;
  asee::WorkflowSettings w;
  NodeParams np;
  bool ok = load(pnh, s, w, np);
  if (ok) {
    std::string why = asee::validate(s);
    if (why.empty()) why = asee::validate_workflow(w, s.robot, s.joint_guard.limit_margin);
    if (!why.empty()) {
      ROS_ERROR("params: %s", why.c_str());
      ok = false;
    }
  }
  if (!ok) {
    ROS_FATAL("asee_control_node: invalid parameters (see above)");
    return 1;
  }
  ControlNode node(nh, s, w, np);
  ROS_INFO("asee_control_node: %s, %g Hz, force_ref %g N, %s", s.robot.name, np.rate_hz, s.force.force_ref,
           np.autostart ? "autostart" : "at home until asee/request 'start'");
  ros::spin();
  return 0;
}
