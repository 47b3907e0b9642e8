// SPDX-License-Identifier: MIT
// asee_ros_test_driver: the ROS integration test's client. Publishes the simulated A-SEE 2.0 rig
// (two D405 clouds of a plane tilted under the probe tip, examples/sim + tests/support) as
// sensor_msgs/PointCloud2 at ~rate_hz [Hz], a WrenchStamped (force.z = ~force [N] +/- noise), a
// Joy stream and joint_states of a kinematic arm that integrates the commanded joint velocities,
// drives the workflow through asee/request, and checks what asee_perception_node and
// asee_control_node publish:
//   - at home, before "start", every command is zero;
//   - after "start" the node lands and scans; after "finish" it returns the joints to q_home
//     and reports home;
//   - every normal is unit, finite and within ~max_angle_deg [deg] of the truth (probe frame);
//   - every normal status is "ok";
//   - every twist (probe and base) and joint velocity is finite and within the library's
//     default limits (SafetySettings, Panda qdot_max);
//   - in steady state the probe is scanning and omega_x, omega_y turn probe z onto the normal
//     (eq. (2): omega_y ~ +atan2(n_x, n_z), omega_x ~ -atan2(n_y, n_z)), v_x, v_y follow the
//     joystick and omega_z = 0 (twist axis at 0).
// Exits 0 when all hold for ~min_normals normals and ~steady_twists consecutive twists, 1 on any
// violation or on ~timeout [s].
#include "asee_ros/organized_to_msg.hpp"
#include "asee_ros/params.hpp"
#include "support/rig_scenes.hpp"

#include <asee/control/probe_controller.hpp>
#include <asee/pipeline/workflow.hpp>

#include <geometry_msgs/TwistStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/Joy.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Float64MultiArray.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace {

int sign(double v) { return (v > 0) - (v < 0); }

// The workflow as the driver sees it: home (commands must be zero), then "start" until the node
// leaves home, scanning checks, then "finish" until it is home again.
enum class Phase { kHome, kScanning, kReturning, kDone };

struct Checker {
  Phase phase = Phase::kHome;
  int home_states = 0;
  bool start_sent = false, returning_seen = false;
  Eigen::Vector3d truth;
  double max_angle_deg = 2.0;
  int steady_needed = 30;
  int min_normals = 60;  // about 2 s of frames at 30 Hz
  asee::SafetySettings limits{};
  int normals = 0, statuses = 0, twists = 0, steady = 0;
  std::string last_state, failure;
  int norm_pairs = 0;  // twist_body/tip_twist_base pairs of one cycle (same stamp) compared
  ros::Time base_stamp, probe_stamp;
  double base_wn = -1.0, probe_wn = -1.0;

  void fail(const std::string& s) {
    if (failure.empty()) failure = s;
  }
  void on_normal(const geometry_msgs::Vector3StampedConstPtr& m) {
    const Eigen::Vector3d n(m->vector.x, m->vector.y, m->vector.z);
    ++normals;
    const double ang = asee::test::angle_deg(n, truth);
    if (!n.allFinite() || std::fabs(n.norm() - 1.0) > 1e-3 || m->header.frame_id != "probe" || !(ang < max_angle_deg)) {
      char b[200];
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
  void on_state(const std_msgs::StringConstPtr& m) {
    last_state = m->data;
    const bool home = last_state.rfind("home ", 0) == 0;
    if (phase == Phase::kHome && home) ++home_states;
    if (phase == Phase::kReturning) {
      if (last_state.rfind("returning ", 0) == 0) returning_seen = true;
      if (home && returning_seen) phase = Phase::kDone;
    }
    if (last_state.rfind("fault ", 0) == 0) fail("the workflow faulted: '" + last_state + "'");
  }
  // Before "start": the node is at home and commands nothing.
  void zero_at_home(double norm, const char* what) {
    if (!start_sent && norm != 0.0) fail(std::string(what) + " not zero at home, before start");
  }
  bool bounded(const geometry_msgs::Twist& t, const char* which) {
    const Eigen::Vector3d v(t.linear.x, t.linear.y, t.linear.z), w(t.angular.x, t.angular.y, t.angular.z);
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
    const geometry_msgs::Twist& t = m->twist;
    zero_at_home(std::hypot(std::hypot(t.linear.x, t.linear.y, t.linear.z), std::hypot(t.angular.x, t.angular.y, t.angular.z)),
                 "tip_twist_base");
    // The return home is a joint motion (bounded in joint space, on_qdot); its tip twist is not
    // held to the scan's Cartesian limits.
    if (phase == Phase::kReturning || phase == Phase::kDone) {
      if (!Eigen::Vector3d(t.linear.x, t.linear.y, t.linear.z).allFinite() ||
          !Eigen::Vector3d(t.angular.x, t.angular.y, t.angular.z).allFinite())
        fail("tip_twist_base not finite while returning");
      return;
    }
    if (!bounded(m->twist, "base")) return;
    base_stamp = m->header.stamp;
    base_wn = Eigen::Vector3d(m->twist.angular.x, m->twist.angular.y, m->twist.angular.z).norm();
    compare_norms();
  }
  // Both twists of one cycle: |omega_base| = |R omega_probe| = |omega_probe|.
  void compare_norms() {
    if (base_stamp != probe_stamp || base_stamp.isZero()) return;
    ++norm_pairs;
    if (std::fabs(base_wn - probe_wn) > 1e-9 + 1e-6 * probe_wn)
      fail("|omega| differs between tip_twist_base (" + std::to_string(base_wn) + ") and twist_body (" +
           std::to_string(probe_wn) + ")");
    base_stamp = ros::Time();
  }
  void on_qdot(const std_msgs::Float64MultiArrayConstPtr& m) {
    if (m->data.size() != 7) return fail("joint_velocities: " + std::to_string(m->data.size()) + " values");
    double largest = 0.0;
    for (int i = 0; i < 7; ++i) {
      const double q = m->data[static_cast<std::size_t>(i)];
      if (!std::isfinite(q) || std::fabs(q) > asee::panda_model().qdot_max[i] + 1e-9)
        fail("joint_velocities[" + std::to_string(i) + "] = " + std::to_string(q));
      qdot(i) = std::isfinite(q) ? q : 0.0;
      largest = std::max(largest, std::fabs(q));
    }
    zero_at_home(largest, "joint_velocities");
    if (returning_seen && largest > return_max_qdot + 1e-9)
      fail("returning at " + std::to_string(largest) + " rad/s, above workflow/return_max_qdot");
  }
  Eigen::Matrix<double, 7, 1> qdot = Eigen::Matrix<double, 7, 1>::Zero();  ///< last command [rad/s]
  double return_max_qdot = asee::WorkflowSettings().return_max_qdot;
  // Steady state: scanning, controller ok, and the twist's direction as the laws predict.
  void on_twist_probe(const geometry_msgs::TwistStampedConstPtr& m) {
    ++twists;
    if (m->header.frame_id != "probe") fail("twist_body frame '" + m->header.frame_id + "'");
    if (!bounded(m->twist, "probe")) return;
    const geometry_msgs::Twist& t = m->twist;
    zero_at_home(std::hypot(std::hypot(t.linear.x, t.linear.y, t.linear.z), std::hypot(t.angular.x, t.angular.y, t.angular.z)),
                 "twist_body");
    if (phase != Phase::kScanning) return;
    const bool scanning = last_state.rfind("scanning status=ok", 0) == 0;
    const double eps = 1e-4;
    bool good = scanning && normals > 0;
    // eq. (2): omega_y = +K_p atan2(n_x, n_z), omega_x = -K_p atan2(n_y, n_z) (+ D terms, 0 here).
    if (std::fabs(truth.x()) > 0.05) good &= sign(t.angular.y) == sign(truth.x()) && std::fabs(t.angular.y) > eps;
    if (std::fabs(truth.y()) > 0.05) good &= sign(t.angular.x) == -sign(truth.y()) && std::fabs(t.angular.x) > eps;
    good &= t.linear.x > eps && t.linear.y < -eps;  // joystick x > 0, y < 0
    good &= std::fabs(t.linear.z) < 0.005;         // force at the reference: v_z ~ 0
    good &= t.angular.z == 0.0;                     // twist axis at 0
    probe_stamp = m->header.stamp;
    probe_wn = Eigen::Vector3d(t.angular.x, t.angular.y, t.angular.z).norm();
    compare_norms();
    steady = good ? steady + 1 : 0;
    if (twists % 30 == 0)
      ROS_INFO("driver: twist %d v (%.4f %.4f %.4f) w (%.4f %.4f %.4f) state '%s' steady %d", twists, t.linear.x,
               t.linear.y, t.linear.z, t.angular.x, t.angular.y, t.angular.z, last_state.c_str(), steady);
  }
  // The scan's checks hold: time to send "finish".
  bool scanned() const {
    return failure.empty() && normals >= min_normals && statuses >= min_normals && steady >= steady_needed &&
           norm_pairs >= 10;
  }
  bool passed() const { return scanned() && phase == Phase::kDone; }
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "asee_ros_test_driver");
  ros::NodeHandle nh, pnh("~");
  double tilt_deg = 15.0, rate_hz = 30.0, force = 3.5, timeout = 60.0;
  std::vector<double> axis = {-1.0, 2.0, 0.0}, joy_axes = {0.6, -0.4, 0.0};
  int width = 424, height = 240, frames = 4;
  Checker chk;
  bool ok = asee_ros::read_real(pnh, "tilt_deg", tilt_deg) && asee_ros::read_list(pnh, "axis", 3, axis) &&
            asee_ros::read_real(pnh, "rate_hz", rate_hz) && asee_ros::read_real(pnh, "force", force) &&
            asee_ros::read_real(pnh, "timeout", timeout) && asee_ros::read_list(pnh, "joy_axes", 3, joy_axes) &&
            asee_ros::read_count(pnh, "width", width, 16) && asee_ros::read_count(pnh, "height", height, 16) &&
            asee_ros::read_count(pnh, "frames", frames, 1) &&
            asee_ros::read_real(pnh, "max_angle_deg", chk.max_angle_deg) &&
            asee_ros::read_count(pnh, "steady_twists", chk.steady_needed, 1) &&
            asee_ros::read_count(pnh, "min_normals", chk.min_normals, 1);
  if (!ok || !(rate_hz > 0)) return 1;
  chk.truth = asee::test::tilted_normal_probe(tilt_deg, Eigen::Vector3d(axis[0], axis[1], axis[2]));

  // A few noisy renders of the static scene, replayed with fresh stamps.
  std::vector<sensor_msgs::PointCloud2> cam1, cam2;
  for (int f = 0; f < frames; ++f) {
    asee::sim::Scene scene;
    asee::test::add_plane_under_tip(scene, chk.truth);
    asee::OrganizedCloud c1, c2;
    asee::test::render_pair(scene, c1, c2, 100 + static_cast<std::uint64_t>(f), width, height);
    cam1.push_back(asee_ros::to_point_cloud2(c1, "cam1"));
    cam2.push_back(asee_ros::to_point_cloud2(c2, "cam2"));
  }
  ROS_INFO("driver: %d frame pairs of %dx%d, plane tilted %.1f deg, truth n_probe (%.4f %.4f %.4f)", frames, width,
           height, tilt_deg, chk.truth.x(), chk.truth.y(), chk.truth.z());

  ros::Publisher p1 = nh.advertise<sensor_msgs::PointCloud2>("cam1/points", 2);
  ros::Publisher p2 = nh.advertise<sensor_msgs::PointCloud2>("cam2/points", 2);
  ros::Publisher pw = nh.advertise<geometry_msgs::WrenchStamped>("wrench", 10);
  ros::Publisher pj = nh.advertise<sensor_msgs::Joy>("joy", 10);
  ros::Publisher pq = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  ros::Publisher pr = nh.advertise<std_msgs::String>("asee/request", 10);
  ros::Subscriber s1 = nh.subscribe("asee/normal_probe", 50, &Checker::on_normal, &chk);
  ros::Subscriber s2 = nh.subscribe("asee/normal_status", 50, &Checker::on_status, &chk);
  ros::Subscriber s3 = nh.subscribe("asee/state", 50, &Checker::on_state, &chk);
  ros::Subscriber s4 = nh.subscribe("asee/twist_body", 50, &Checker::on_twist_probe, &chk);
  ros::Subscriber s5 = nh.subscribe("asee/tip_twist_base", 50, &Checker::on_twist_base, &chk);
  ros::Subscriber s6 = nh.subscribe("asee/joint_velocities", 50, &Checker::on_qdot, &chk);

  // The arm starts away from home, so that the return is a motion (each joint 0.05-0.15 rad off).
  const Eigen::Matrix<double, 7, 1> q_home = asee::WorkflowSettings().q_home;
  Eigen::Matrix<double, 7, 1> q = q_home;
  q << q_home(0) + 0.10, q_home(1) - 0.10, q_home(2) + 0.05, q_home(3) + 0.15, q_home(4) - 0.10, q_home(5) + 0.10,
      q_home(6) - 0.05;
  const double home_tolerance = asee::WorkflowSettings().home_tolerance;
  auto request = [&pr](const char* what) {
    std_msgs::String r;
    r.data = what;
    pr.publish(r);
  };
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);  // [N]
  ros::Rate rate(rate_hz);
  const ros::WallTime t0 = ros::WallTime::now();
  std::size_t k = 0;
  while (ros::ok()) {
    const ros::Time now = ros::Time::now();
    sensor_msgs::PointCloud2& m1 = cam1[k % cam1.size()];
    sensor_msgs::PointCloud2& m2 = cam2[k % cam2.size()];
    m1.header.stamp = now;
    m2.header.stamp = now + ros::Duration(0.002);  // the two cameras are not exactly in step
    p1.publish(m1);
    p2.publish(m2);
    geometry_msgs::WrenchStamped w;
    w.header.stamp = now;
    w.header.frame_id = "probe";
    w.wrench.force.z = force + noise(rng);
    pw.publish(w);
    sensor_msgs::Joy j;
    j.header.stamp = now;
    j.axes.assign(joy_axes.begin(), joy_axes.end());
    pj.publish(j);
    // The arm: held while scanning (the clouds are static), integrating the commanded joint
    // velocities while returning home.
    if (chk.phase == Phase::kReturning) q += chk.qdot / rate_hz;
    sensor_msgs::JointState js;
    js.header.stamp = now;
    for (int i = 0; i < 7; ++i) {
      js.name.push_back("panda_joint" + std::to_string(i + 1));
      js.position.push_back(q(i));
    }
    pq.publish(js);
    // The operator: "start" once the node has shown itself at home, "finish" after the scan.
    if (chk.phase == Phase::kHome && chk.home_states >= 10) {
      if (chk.last_state.rfind("home ", 0) == 0) {
        request("start");
        chk.start_sent = true;
      } else {
        chk.phase = Phase::kScanning;
        ROS_INFO("driver: started, state '%s'", chk.last_state.c_str());
      }
    }
    if (chk.phase == Phase::kScanning && chk.scanned()) {
      chk.phase = Phase::kReturning;
      ROS_INFO("driver: scan checks passed; finish");
    }
    if (chk.phase == Phase::kReturning && !chk.returning_seen) request("finish");
    ++k;
    ros::spinOnce();
    if (chk.phase == Phase::kDone && (q - q_home).cwiseAbs().maxCoeff() > home_tolerance + 0.01)
      chk.fail("home reported with the joints " + std::to_string((q - q_home).cwiseAbs().maxCoeff()) + " rad away");
    if (!chk.failure.empty() || chk.passed()) break;
    if ((ros::WallTime::now() - t0).toSec() > timeout) {
      chk.fail("timeout after " + std::to_string(timeout) + " s: " + std::to_string(chk.normals) + " normals, " +
               std::to_string(chk.statuses) + " statuses, " + std::to_string(chk.twists) + " twists, steady " +
               std::to_string(chk.steady) + ", " + std::to_string(chk.norm_pairs) + " twist pairs, phase " +
               std::to_string(static_cast<int>(chk.phase)) + ", last state '" + chk.last_state + "'");
      break;
    }
    rate.sleep();
  }
  if (!chk.failure.empty() || !chk.passed()) {
    std::fprintf(stderr, "asee_ros_test_driver: FAIL: %s\n", chk.failure.empty() ? "interrupted" : chk.failure.c_str());
    return 1;
  }
  std::printf("asee_ros_test_driver: PASS: home with zero commands, landing and scanning: %d normals within %.1f deg, "
              "%d statuses ok, %d twists; returned home (joints %.4f rad from q_home), last state '%s'\n",
              chk.normals, chk.max_angle_deg, chk.statuses, chk.twists, (q - q_home).cwiseAbs().maxCoeff(),
              chk.last_state.c_str());
  return 0;
}
