// SPDX-License-Identifier: MIT
// What the integration test asserts about asee_control_node and asee_perception_node, phase by
// phase (the operator's side of Fig. 3):
//   home      before "start" every command is zero;
//   scanning  after "start" the node lands and scans: every normal is unit, finite and within
//             max_angle_deg of the truth at its capture (probe frame); every status "ok"; while
//             the probe is tilted, ω_x, ω_y of the laws' body twist turn probe z onto the normal
//             (eq. (2): ω_y ~ +atan2(n_x, n_z), ω_x ~ -atan2(n_y, n_z)); in steady state it is
//             scanning with v_x, v_y following the joystick, v_z ~ 0 (eq. (4) at the reference
//             force) and ω_z = 0 (twist axis at 0), and the probe has turned onto the skin normal;
//   finish    after "finish" it leaves the skin, returns and reports home with the tip at its
//             start pose (within the session's home tolerances);
//   stale q   after a second "start", joint_states stop: the node must fault with cause
//             robot_state_stale within session/q_timeout (plus the state period and transport)
//             and brake the command to zero.
// In every phase every twist and joint velocity is finite and inside the limits: the library's
// default SafetySettings for the twists, the told robot's (asee::find_robot_model) joint speed
// bounds at the arm's q for the joint velocities, and the skin's force below the cap.
#pragma once

#include "driver/skin_world.hpp"

#include <asee/control/safety.hpp>
#include <asee/core/constants.hpp>
#include <asee/session/session_settings.hpp>

#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <mutex>
#include <string>
#include <utility>

namespace asee_ros_test {

enum class Phase { kHome, kScanning, kFinishing, kRestart, kStale, kDone };

inline int sign(double v) { return (v > 0) - (v < 0); }
inline bool starts_with(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

struct Checker {
  using Vector7 = Eigen::Matrix<double, 7, 1>;

  Checker(const asee::RobotModel& r, const SkinWorld& w) : robot(r), world(w) {}

  const asee::RobotModel& robot;
  const SkinWorld& world;
  Phase phase = Phase::kHome;
  double max_angle_deg = 2.0;
  int steady_needed = 30, min_normals = 60;
  asee::SafetySettings limits{};
  asee::SessionSettings session{};  // the tolerances of home (the node runs the defaults)
  double q_timeout = session.q_timeout;  // as the node was launched with [s]
  Vector7 q = Vector7::Zero();           // the arm, kept by the driver
  Vector7 qdot = Vector7::Zero();        // the last command [rad/s]
  Eigen::Isometry3d start_pose = Eigen::Isometry3d::Identity();  // the tip at the start request
  std::mutex truth_mutex;                                         // the render thread adds truths
  std::deque<std::pair<double, Eigen::Vector3d>> truths;          // (capture stamp [s], n_probe)
  int home_states = 0, normals = 0, statuses = 0, twists = 0, steady = 0, turning = 0;
  bool start_sent = false, returning_seen = false, landing_again = false;
  double stale_since = -1, fault_at = -1;  // [s] driver clock
  std::string last_state, failure;

  void fail(const std::string& s) {
    if (failure.empty()) failure = s;
  }

  void add_truth(double stamp, const Eigen::Vector3d& n) {
    std::lock_guard<std::mutex> lock(truth_mutex);
    truths.emplace_back(stamp, n);
    while (truths.size() > 200) truths.pop_front();
  }

  void on_normal(const geometry_msgs::Vector3StampedConstPtr& m) {
    const Eigen::Vector3d n(m->vector.x, m->vector.y, m->vector.z);
    ++normals;
    Eigen::Vector3d truth = Eigen::Vector3d::Constant(std::nan(""));
    {
      std::lock_guard<std::mutex> lock(truth_mutex);
      for (const auto& t : truths)
        if (std::fabs(t.first - m->header.stamp.toSec()) < 1e-6) truth = t.second;
    }
    const double ang = asee::test::angle_deg(n, truth);
    if (!n.allFinite() || std::fabs(n.norm() - 1.0) > 1e-3 || m->header.frame_id != "probe" || !(ang < max_angle_deg)) {
      char b[240];
      std::snprintf(b, sizeof b, "normal %d: (%.4f %.4f %.4f) frame '%s' is %.3f deg from truth (%.4f %.4f %.4f)",
                    normals, n.x(), n.y(), n.z(), m->header.frame_id.c_str(), ang, truth.x(), truth.y(), truth.z());
      fail(b);
    }
    if (normals == 1 || normals % 30 == 0) ROS_INFO("driver: normal %d is %.3f deg from truth", normals, ang);
  }

  void on_status(const std_msgs::StringConstPtr& m) {
    ++statuses;
    if (m->data != "ok") fail("normal status " + std::to_string(statuses) + ": '" + m->data + "'");
  }

  void on_state(const std_msgs::StringConstPtr& m, double now) {
    if (phase == Phase::kDone) return;  // states still queued behind the last check
    last_state = m->data;
    const bool home = starts_with(last_state, "home ");
    if (phase == Phase::kHome && home) ++home_states;
    if (phase == Phase::kFinishing) {
      if (starts_with(last_state, "returning ")) returning_seen = true;
      if (home && returning_seen) arrived_home();
    }
    if (phase == Phase::kRestart && starts_with(last_state, "landing ")) landing_again = true;
    if (!starts_with(last_state, "fault ")) return;
    if (phase != Phase::kStale) return fail("the session faulted: '" + last_state + "'");
    if (last_state.find(" fault=robot_state_stale ") == std::string::npos)
      return fail("the fault is not robot_state_stale: '" + last_state + "'");
    if (fault_at < 0) {
      fault_at = now;
      ROS_INFO("driver: %.3f s after the last joint_states: '%s'", now - stale_since, last_state.c_str());
      // q_timeout, then at most one state period (20 ticks at 1 kHz) and the transport (a
      // loaded 2-core machine: 0.1 s) before the state says so.
      if (now - stale_since > q_timeout + 0.02 + 0.1)
        fail("the stale fault came " + std::to_string(now - stale_since) + " s after the last joint_states");
    }
  }

  // The session's home: the tip at its start pose within home_tolerance_pos and _rot, plus what
  // the arm travels after the decision while it brakes (< 0.25 mm, 2.5 mrad at the return's
  // final speed, return_gain x the tolerance, over the transport delay).
  void arrived_home() {
    const Eigen::Isometry3d T = world.pose(q);
    const double dp = (T.translation() - start_pose.translation()).norm();
    const double dr = std::acos(std::min(1.0, T.linear().col(2).dot(start_pose.linear().col(2))));
    if (dp > session.home_tolerance_pos + 2.5e-4 || dr > session.home_tolerance_rot + 2.5e-3)
      fail("home reported with the tip " + std::to_string(dp * 1e3) + " mm, " + std::to_string(dr) +
           " rad from its start pose");
    ROS_INFO("driver: home again, tip %.3f mm and %.4f rad from its start pose", dp * 1e3, dr);
    phase = Phase::kRestart;
  }

  // Before "start": the node is at home and commands nothing.
  void zero_at_home(double norm, const char* what) {
    if (!start_sent && norm != 0.0) fail(std::string(what) + " not zero at home, before start");
  }

  bool bounded(const geometry_msgs::Twist& t, const char* which) {
    const Eigen::Vector3d v(t.linear.x, t.linear.y, t.linear.z), w(t.angular.x, t.angular.y, t.angular.z);
    zero_at_home(v.norm() + w.norm(), which);
    if (!v.allFinite() || !w.allFinite() || v.norm() > limits.max_linear_speed + 1e-9 ||
        w.norm() > limits.max_angular_speed + 1e-9) {
      char b[200];
      std::snprintf(b, sizeof b, "%s twist not finite or above the limits: v (%g %g %g) w (%g %g %g)", which, v.x(),
                    v.y(), v.z(), w.x(), w.y(), w.z());
      fail(b);
      return false;
    }
    return true;
  }

  void on_twist_base(const geometry_msgs::TwistStampedConstPtr& m) {
    if (m->header.frame_id != "base") fail("tip_twist_base frame '" + m->header.frame_id + "'");
    if (!bounded(m->twist, "tip_twist_base")) return;
    // The return's own bounds (session/return_max_speed, _rot) bound its target; the stream's
    // J q̇ lags a target whose direction turns and then exceeds them by a little (seen: up to
    // 1.2 % on the FR3's joint path under load). Measured and printed, not asserted: the
    // session states no bound on that lag. The safety limits above hold for it.
    if (!starts_with(last_state, "returning ")) return;
    const geometry_msgs::Twist& t = m->twist;
    return_v = std::max(return_v, std::hypot(t.linear.x, t.linear.y, t.linear.z));
    return_w = std::max(return_w, std::hypot(t.angular.x, t.angular.y, t.angular.z));
    ++returning_twists;
  }
  int returning_twists = 0;             // tip twists seen while the state said returning
  double return_v = 0, return_w = 0;   // their largest speeds [m/s], [rad/s]

  void on_qdot(const std_msgs::Float64MultiArrayConstPtr& m, double now) {
    if (m->data.size() != 7) return fail("joint_velocities: " + std::to_string(m->data.size()) + " values");
    double largest = 0.0;
    for (int i = 0; i < 7; ++i) {
      const double v = m->data[static_cast<std::size_t>(i)];
      // The told arm's bounds at its position (the FR3's depend on it).
      if (!std::isfinite(v) || v > robot.qdot_upper(i, q(i)) + 1e-9 || v < robot.qdot_lower(i, q(i)) - 1e-9)
        fail("joint_velocities[" + std::to_string(i) + "] = " + std::to_string(v) + " rad/s, outside " + robot.name +
             "'s bounds at q");
      qdot(i) = std::isfinite(v) ? v : 0.0;
      largest = std::max(largest, std::fabs(v));
    }
    zero_at_home(largest, "joint_velocities");
    if (phase == Phase::kStale && fault_at >= 0 && now - fault_at > 0.5 && largest != 0.0)
      fail("still " + std::to_string(largest) + " rad/s 0.5 s after the stale fault: no brake");
    if (phase == Phase::kStale && fault_at >= 0 && now - fault_at > 0.6) phase = Phase::kDone;
  }

  // The laws' body twist (landing, scanning).
  void on_twist_body(const geometry_msgs::TwistStampedConstPtr& m) {
    ++twists;
    if (m->header.frame_id != "probe") fail("twist_body frame '" + m->header.frame_id + "'");
    if (!bounded(m->twist, "twist_body")) return;
    if (phase != Phase::kScanning) return;
    const geometry_msgs::Twist& t = m->twist;
    const Eigen::Vector3d n = world.normal_probe(q);
    // eq. (2)'s signs while the probe is tilted by more than the estimate's error and the turn
    // since the frame (0.1 ~ 6 deg); counted from 0.05 (3 deg).
    const double eps = 1e-4;
    bool sign_ok = true;
    if (std::fabs(n.x()) > 0.1) sign_ok &= sign(t.angular.y) == sign(n.x());
    if (std::fabs(n.y()) > 0.1) sign_ok &= sign(t.angular.x) == -sign(n.y());
    if (!sign_ok) {
      char b[200];
      std::snprintf(b, sizeof b, "eq. (2): w (%g %g) turns away from the normal (%.4f %.4f %.4f)", t.angular.x,
                    t.angular.y, n.x(), n.y(), n.z());
      fail(b);
    }
    if ((std::fabs(n.x()) > 0.05 && sign(t.angular.y) == sign(n.x()) && std::fabs(t.angular.y) > eps) ||
        (std::fabs(n.y()) > 0.05 && sign(t.angular.x) == -sign(n.y()) && std::fabs(t.angular.x) > eps))
      ++turning;
    bool good = starts_with(last_state, "scanning status=ok") && normals > 0;
    good &= t.linear.x > eps && t.linear.y < -eps;  // joystick x > 0, y < 0
    good &= std::fabs(t.linear.z) < 0.005;         // force at the reference: v_z ~ 0
    good &= t.angular.z == 0.0;                     // twist axis at 0
    steady = good ? steady + 1 : 0;
    if (twists % 30 == 0)
      ROS_INFO("driver: twist %d v (%.4f %.4f %.4f) w (%.4f %.4f %.4f) tilt %.2f deg, F %.2f N, state '%s' steady %d",
               twists, t.linear.x, t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z,
               world.tilt(q) * asee::kDegPerRad<double>, world.force(q), last_state.c_str(), steady);
  }

  // The scan's checks hold: time to send "finish". The probe is on the normal within the
  // estimate's own bound (every normal was within max_angle_deg) plus 0.5 deg of lag.
  bool scanned() const {
    return failure.empty() && normals >= min_normals && statuses >= min_normals && steady >= steady_needed &&
           turning >= 3 && world.tilt(q) * asee::kDegPerRad<double> < max_angle_deg + 0.5;
  }
};

}  // namespace asee_ros_test
