// SPDX-License-Identifier: MIT
// asee_control_node: the paper's control half (Sec. II-C to II-E) on ROS, a thin driver around
// asee::ScanSession (the workflow of Fig. 3, the laws of eqs. (2)-(7) on each new frame, the
// 1 kHz supervisor, the return to the start pose and the JointSpaceShaper's stream). A 1 kHz
// timer ticks the session; the callbacks only write its inputs:
//   joint_states    q [rad], stamped with the message's header stamp;
//   wrench          force.z along probe z [N], > 0 pressing, stamped with its header stamp;
//   joy             the operator's slide (x, y) and twist, zero once older than ~joy/timeout;
//   asee/request    "start", "finish", "reset_fault", "stop" (one tick each; ~autostart: "start");
//   asee/diagnostics + asee/normal_probe  the perception node's frames, posted into the
//                   session's PerceptionMailbox with their capture stamp (perception_frames.hpp).
// Each tick publishes the session's command: asee/joint_velocities (q̇ [rad/s], the command of
// the joint path) and asee/tip_twist_base (the probe tip's twist in the base frame, [v; ω]
// [m/s; rad/s], the command of the Cartesian path); ~path names the one the robot takes. On each
// control step asee/twist_body (the laws' body twist, probe frame; zero outside landing and
// scanning). asee/state every ~state_every
// ticks and on each change of state or fault: "<state> status= fault=<cause> perception= flags=".
// The session judges every stamp against `now` = ros::Time::now() at the tick: a joint_states or
// wrench stamped on another machine's clock needs the clocks synchronized well below
// session/q_timeout. A late timer tick (a loaded machine) makes the inputs older, never newer:
// the stale checks still hold. The shaper steps 1 ms per tick; roscpp runs a missed period at
// once, so a tick closer than 0.95 ms (steady clock) to the last is skipped: the stream then never
// steps faster than its period, and the shaper's joint_fraction (<= 0.9) of the acceleration and
// jerk limits stays inside them in wall time ((1/0.95)^2 x 0.9 < 1).
// Threads: ros::spin() runs every callback and the timer on this one thread, so the inputs need
// no lock; the mailbox is wait-free anyway. Nothing is allocated in the tick but what roscpp's
// publish() itself allocates (the messages are reused).
#include "asee_ros/control_params.hpp"
#include "asee_ros/joint_positions.hpp"
#include "asee_ros/perception_frames.hpp"
#include "asee_ros/session_state_text.hpp"

#include <asee/session/scan_session.hpp>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/Joy.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

namespace {

using asee_ros::ControlNodeParams;

/// A header stamp [s], or the receipt time when the sender left it zero.
double stamp_or_now(const ros::Time& stamp) { return stamp.isZero() ? ros::Time::now().toSec() : stamp.toSec(); }

/// A count written by the perception node's diagnostics; 0 unless finite and >= 0.
std::size_t count(const std::string& text) {
  const double v = std::strtod(text.c_str(), nullptr);
  return std::isfinite(v) && v >= 0 ? static_cast<std::size_t>(v) : 0;
}

void set_twist(geometry_msgs::TwistStamped& m, const Eigen::Matrix<double, 6, 1>& v, const ros::Time& t) {
  m.header.stamp = t;
  m.twist.linear.x = v(0);
  m.twist.linear.y = v(1);
  m.twist.linear.z = v(2);
  m.twist.angular.x = v(3);
  m.twist.angular.y = v(4);
  m.twist.angular.z = v(5);
}

class ControlNode {
 public:
  ControlNode(ros::NodeHandle& nh, const ControlNodeParams& np) : np_(np), frames_(session_.mailbox()) {
    request_.start = np_.autostart;
    twist_body_.header.frame_id = np_.probe_frame;
    tip_twist_.header.frame_id = np_.base_frame;
    qdot_.data.assign(7, 0.0);
    state_.data.reserve(kStateChars);
    std::strcpy(perception_.data(), "none");
    sub_normal_ = nh.subscribe("asee/normal_probe", 5, &ControlNode::on_normal, this);
    sub_diag_ = nh.subscribe("asee/diagnostics", 5, &ControlNode::on_diagnostics, this);
    sub_wrench_ = nh.subscribe("wrench", 5, &ControlNode::on_wrench, this);
    sub_joy_ = nh.subscribe("joy", 5, &ControlNode::on_joy, this);
    sub_joints_ = nh.subscribe("joint_states", 5, &ControlNode::on_joints, this);
    sub_request_ = nh.subscribe("asee/request", 10, &ControlNode::on_request, this);
    pub_twist_body_ = nh.advertise<geometry_msgs::TwistStamped>("asee/twist_body", 5);
    pub_tip_twist_base_ = nh.advertise<geometry_msgs::TwistStamped>("asee/tip_twist_base", 50);
    pub_qdot_ = nh.advertise<std_msgs::Float64MultiArray>("asee/joint_velocities", 50);
    pub_state_ = nh.advertise<std_msgs::String>("asee/state", 10);
  }

  /// `session` configured: called once by main() before spinning.
  asee::ScanSession& session() { return session_; }

  void start(ros::NodeHandle& nh) {
    // The session's shaper steps 1 ms per tick (validate_session: shaper period 1 ms).
    timer_ = nh.createTimer(ros::Duration(session_.settings().shaper.period), &ControlNode::on_tick, this);
  }

 private:
  static constexpr std::size_t kStateChars = 256;

  void on_normal(const geometry_msgs::Vector3StampedConstPtr& m) {
    frames_.on_normal(stamp_or_now(m->header.stamp),
                      Eigen::Vector3f(float(m->vector.x), float(m->vector.y), float(m->vector.z)));
  }
  // The frame's record: its status (the message), camera counts and min(d_z) (the values).
  void on_diagnostics(const diagnostic_msgs::DiagnosticArrayConstPtr& m) {
    if (m->status.empty()) return;
    const diagnostic_msgs::DiagnosticStatus& d = m->status.front();
    asee_ros::FrameRecord r;
    r.stamp = stamp_or_now(m->header.stamp);
    r.normal_ok = d.message == asee::to_string(asee::Status::kOk);
    static const std::string k1 = asee_ros::count_key("cam1_in"), k2 = asee_ros::count_key("cam2_in");
    for (const diagnostic_msgs::KeyValue& kv : d.values) {
      // Counts are written as numbers (a large one in exponent form): read as a real.
      if (kv.key == k1) r.cam1_in = count(kv.value);
      if (kv.key == k2) r.cam2_in = count(kv.value);
      if (kv.key == asee_ros::kNearDzKey) r.near_dz = std::strtof(kv.value.c_str(), nullptr);
      if (kv.key == asee_ros::kSigmaKey) r.sigma_deg = std::strtof(kv.value.c_str(), nullptr);
    }
    std::snprintf(perception_.data(), perception_.size(), "%s", d.message.c_str());
    frames_.on_record(r);
  }
  void on_wrench(const geometry_msgs::WrenchStampedConstPtr& m) {
    if (!m->header.frame_id.empty() && m->header.frame_id != np_.probe_frame)
      ROS_WARN_ONCE("wrench: frame '%s', not '%s': force.z is read as the force along probe z",
                    m->header.frame_id.c_str(), np_.probe_frame.c_str());
    in_.force_z = m->wrench.force.z;  // the session refuses a non-finite one (force_stale)
    in_.force_stamp = stamp_or_now(m->header.stamp);
  }
  void on_joy(const sensor_msgs::JoyConstPtr& m) {
    auto axis = [&m](int i) { return i < static_cast<int>(m->axes.size()) ? static_cast<double>(m->axes[i]) : 0.0; };
    joy_.x = axis(np_.axis_x);
    joy_.y = axis(np_.axis_y);
    joy_.twist = axis(np_.axis_twist);
    joy_stamp_ = stamp_or_now(m->header.stamp);
  }
  // Requests hold until the next tick, which consumes them.
  void on_request(const std_msgs::StringConstPtr& m) {
    if (m->data == "start") {
      request_.start = true;
    } else if (m->data == "finish") {
      request_.finish = true;
    } else if (m->data == "reset_fault") {
      request_.reset_fault = true;
    } else if (m->data == "stop") {
      request_.stop = true;
    } else {
      ROS_WARN("asee/request: '%s' is not start, finish, reset_fault or stop; ignored", m->data.c_str());
    }
  }
  void on_joints(const sensor_msgs::JointStateConstPtr& m) {
    int found = 0;
    if (!asee_ros::joint_positions(*m, np_.joint_names, in_.q, found)) {
      ROS_WARN_THROTTLE(5.0, "joint_states: %d of the 7 ~joint_names found (or fewer than 7 positions); ignored",
                        found);
      return;
    }
    in_.q_stamp = stamp_or_now(m->header.stamp);
  }

  void on_tick(const ros::TimerEvent&) {
    const auto wall = std::chrono::steady_clock::now();
    if (ticked_ && std::chrono::duration<double>(wall - last_tick_).count() < 0.95 * session_.settings().shaper.period)
      return;  // a missed period run at once: skipped (see the file comment)
    ticked_ = true;
    last_tick_ = wall;
    const ros::Time t = ros::Time::now();
    in_.now = t.toSec();
    in_.request = request_;
    request_ = asee::SessionRequest{};
    // A joystick stamp in the future or older than the timeout reads as zero.
    const double joy_age = in_.now - joy_stamp_;
    in_.joystick = joy_age >= 0.0 && joy_age <= np_.joy_timeout ? joy_ : asee::JoystickAxes<double>{};
    const asee::SessionState before = session_.state();
    const asee::FaultCause fault_before = session_.fault();
    // The status is the command's meaning (docs/safety.md); the command is the one to send
    // whatever it says, and asee/state reports it.
    session_.tick(in_, out_);
    // The session writes finite commands; a non-finite one is never sent (zero instead).
    if (!out_.qdot.allFinite() || !out_.tip_twist_base.allFinite()) {
      ROS_ERROR_THROTTLE(1.0, "asee_control_node: non-finite command from the session; sending zero");
      out_.qdot.setZero();
      out_.tip_twist_base.setZero();
    }
    if (out_.flags.start_refused) ROS_WARN("asee_control_node: %s", session_.refusal());
    if (out_.fault != fault_before && out_.state == asee::SessionState::kFault)
      ROS_ERROR("asee_control_node: fault %s", asee::to_string(out_.fault));
    publish(t, out_.state != before || out_.fault != fault_before);
  }

  void publish(const ros::Time& t, bool changed) {
    for (int i = 0; i < 7; ++i) qdot_.data[static_cast<std::size_t>(i)] = out_.qdot(i);
    pub_qdot_.publish(qdot_);
    set_twist(tip_twist_, out_.tip_twist_base, t);
    pub_tip_twist_base_.publish(tip_twist_);
    if (out_.flags.control_step) {
      const bool laws = out_.state == asee::SessionState::kLanding || out_.state == asee::SessionState::kScanning;
      set_twist(twist_body_, laws ? session_.last_control().twist_body : Eigen::Matrix<double, 6, 1>::Zero(), t);
      pub_twist_body_.publish(twist_body_);
    }
    if (changed || ++ticks_since_state_ >= np_.state_every) {
      ticks_since_state_ = 0;
      std::array<char, kStateChars> text{};
      asee_ros::session_state_text(out_, perception_.data(), text.data(), text.size());
      state_.data.assign(text.data());  // within the reserved capacity
      pub_state_.publish(state_);
    }
  }

  ControlNodeParams np_;
  asee::ScanSession session_;
  asee_ros::FrameAssembler frames_;
  asee::SessionInput in_{};
  asee::SessionRequest request_{};
  asee::SessionOutput out_{};
  asee::JoystickAxes<double> joy_{};
  double joy_stamp_ = -std::numeric_limits<double>::infinity();
  std::array<char, 48> perception_{};  // the last frame's status
  int ticks_since_state_ = 0;
  bool ticked_ = false;
  std::chrono::steady_clock::time_point last_tick_{};
  geometry_msgs::TwistStamped twist_body_, tip_twist_;
  std_msgs::Float64MultiArray qdot_;
  std_msgs::String state_;
  ros::Subscriber sub_normal_, sub_diag_, sub_wrench_, sub_joy_, sub_joints_, sub_request_;
  ros::Publisher pub_twist_body_, pub_tip_twist_base_, pub_qdot_, pub_state_;
  ros::Timer timer_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "asee_control_node");
  ros::NodeHandle nh, pnh("~");
  asee::ProbeControllerSettings<double> c;
  asee::SessionSettings s;
  ControlNodeParams np;
  if (!asee_ros::load_control_params(pnh, c, s, np)) {
    ROS_FATAL("asee_control_node: invalid parameters (see above)");
    return 1;
  }
  ControlNode node(nh, np);
  if (node.session().configure(c, s) != asee::Status::kOk) {
    ROS_FATAL("asee_control_node: ScanSession::configure refused the settings");
    return 1;
  }
  node.start(nh);
  ROS_INFO("asee_control_node: %s, %s path, 1 kHz, force_ref %g N, session/q_timeout %g s, %s", c.robot.name,
           s.path == asee::CommandPath::kJointVelocity ? "joint velocity" : "Cartesian velocity", c.force.force_ref,
           s.q_timeout, np.autostart ? "autostart" : "at home until asee/request 'start'");
  ros::spin();
  return 0;
}
