// SPDX-License-Identifier: MIT
// asee_ros_test_driver: the ROS integration test's client. Simulates the rig and the arm
// (driver/skin_world.hpp: a kinematic ~robot whose joints follow asee/joint_velocities, a skin
// ~gap [m] beyond the tip tilted ~tilt_deg about ~axis, a spring of ~stiffness [N/m]) and
// publishes what a real rig would: joint_states and the wrench (force along probe z [N] +/- 0.05 N
// noise) at ~state_rate_hz [Hz] stamped with the arm's time, a Joy stream, and both D405 clouds
// rendered from the probe's pose at ~rate_hz [Hz] (a thread of their own: rendering takes
// milliseconds the joint_states must not wait for). It drives the workflow through asee/request
// and asserts driver/scan_checker.hpp: home, landing, scanning, finish, return home, then a second
// start whose joint_states stop: the node must fault robot_state_stale and brake.
// Exits 0 when every check holds, 1 on any violation or on ~timeout [s].
#include "asee_ros/organized_to_msg.hpp"
#include "asee_ros/params.hpp"
#include "driver/scan_checker.hpp"
#include "driver/skin_world.hpp"

#include <asee/pipeline/workflow_settings.hpp>
#include <asee/robot/robot_model.hpp>

#include <ros/ros.h>
#include <geometry_msgs/WrenchStamped.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/Joy.h>
#include <sensor_msgs/PointCloud2.h>

#include <atomic>
#include <cstdio>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using asee_ros_test::Phase;
using Vector7 = Eigen::Matrix<double, 7, 1>;

/// The arm's joints as the render thread reads them, with their stamp.
struct ArmState {
  std::mutex m;
  Vector7 q = Vector7::Zero();
  ros::Time stamp;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "asee_ros_test_driver");
  ros::NodeHandle nh, pnh("~");
  double tilt_deg = 15.0, rate_hz = 30.0, state_rate_hz = 500.0, timeout = 90.0, gap = 0.01, stiffness = 1000.0;
  std::vector<double> axis = {-1.0, 2.0, 0.0}, joy_axes = {0.6, -0.4, 0.0};
  // The Panda's q_home, each joint 0.05-0.15 rad off it (away from its soft bands).
  const Vector7 home = asee::WorkflowSettings().q_home;
  std::vector<double> q_start = {home(0) + 0.10, home(1) - 0.10, home(2) + 0.05, home(3) + 0.15,
                                 home(4) - 0.10, home(5) + 0.10, home(6) - 0.05};
  std::string robot_name = "panda";
  int width = 424, height = 240;
  asee::RobotModel robot;
  double q_timeout = asee::SessionSettings().q_timeout;
  int steady = 30, min_normals = 60;
  double max_angle_deg = 2.0;
  bool ok = asee_ros::read_real(pnh, "tilt_deg", tilt_deg) && asee_ros::read_list(pnh, "axis", 3, axis) &&
            asee_ros::read_real(pnh, "rate_hz", rate_hz) && asee_ros::read_real(pnh, "state_rate_hz", state_rate_hz) &&
            asee_ros::read_real(pnh, "timeout", timeout) && asee_ros::read_list(pnh, "joy_axes", 3, joy_axes) &&
            asee_ros::read_real(pnh, "gap", gap) && asee_ros::read_real(pnh, "stiffness", stiffness) &&
            asee_ros::read_list(pnh, "q_start", 7, q_start) && asee_ros::read_string(pnh, "robot", robot_name) &&
            asee_ros::read_real(pnh, "q_timeout", q_timeout) && asee_ros::read_count(pnh, "width", width, 16) &&
            asee_ros::read_count(pnh, "height", height, 16) && asee_ros::read_real(pnh, "max_angle_deg", max_angle_deg) &&
            asee_ros::read_count(pnh, "steady_twists", steady, 1) &&
            asee_ros::read_count(pnh, "min_normals", min_normals, 1);
  if (ok && !asee::find_robot_model(robot_name.c_str(), robot)) {
    ROS_ERROR("param ~robot: '%s' is not %s", robot_name.c_str(), asee::kRobotNames);
    ok = false;
  }
  if (!ok || !(rate_hz > 0 && state_rate_hz >= rate_hz && stiffness > 0 && gap >= 0)) {
    ROS_ERROR("asee_ros_test_driver: invalid parameters");
    return 1;
  }
  Vector7 q0;
  for (int i = 0; i < 7; ++i) q0(i) = q_start[static_cast<std::size_t>(i)];
  const Eigen::Vector3d n0 = asee::test::tilted_normal_probe(tilt_deg, Eigen::Vector3d(axis[0], axis[1], axis[2]));
  const asee_ros_test::SkinWorld world(robot, q0, n0, gap, stiffness);
  asee_ros_test::Checker chk(robot, world);
  chk.q = q0;
  chk.q_timeout = q_timeout;
  chk.max_angle_deg = max_angle_deg;
  chk.steady_needed = steady;
  chk.min_normals = min_normals;
  ROS_INFO("driver: %s, skin %.1f mm beyond the tip tilted %.1f deg (n_probe %.4f %.4f %.4f), %.0f N/m; "
           "clouds %dx%d at %.0f Hz, joint_states at %.0f Hz",
           robot.name, gap * 1e3, tilt_deg, n0.x(), n0.y(), n0.z(), stiffness, width, height, rate_hz, state_rate_hz);

  ros::Publisher p1 = nh.advertise<sensor_msgs::PointCloud2>("cam1/points", 2);
  ros::Publisher p2 = nh.advertise<sensor_msgs::PointCloud2>("cam2/points", 2);
  ros::Publisher pw = nh.advertise<geometry_msgs::WrenchStamped>("wrench", 10);
  ros::Publisher pj = nh.advertise<sensor_msgs::Joy>("joy", 10);
  ros::Publisher pq = nh.advertise<sensor_msgs::JointState>("joint_states", 10);
  ros::Publisher pr = nh.advertise<std_msgs::String>("asee/request", 10);
  double now_s = 0;  // the main loop's clock, for the callbacks [s]
  ros::Subscriber s1 = nh.subscribe("asee/normal_probe", 50, &asee_ros_test::Checker::on_normal, &chk);
  ros::Subscriber s2 = nh.subscribe("asee/normal_status", 50, &asee_ros_test::Checker::on_status, &chk);
  ros::Subscriber s3 = nh.subscribe<std_msgs::String>(
      "asee/state", 50, [&](const std_msgs::StringConstPtr& m) { chk.on_state(m, now_s); });
  ros::Subscriber s4 = nh.subscribe("asee/twist_body", 50, &asee_ros_test::Checker::on_twist_body, &chk);
  ros::Subscriber s5 = nh.subscribe("asee/tip_twist_base", 2000, &asee_ros_test::Checker::on_twist_base, &chk);
  ros::Subscriber s6 = nh.subscribe<std_msgs::Float64MultiArray>(
      "asee/joint_velocities", 2000, [&](const std_msgs::Float64MultiArrayConstPtr& m) { chk.on_qdot(m, now_s); });

  // The render thread: the clouds of the probe's pose at the last published joint_states,
  // stamped with that pose's time (the truth of its normal is kept under the same stamp).
  ArmState arm;
  arm.q = q0;
  arm.stamp = ros::Time::now();
  std::atomic<bool> running{true};
  std::thread render([&] {
    ros::Rate r(rate_hz);
    for (std::uint64_t k = 0; running && ros::ok(); ++k) {
      Vector7 q;
      ros::Time t;
      {
        std::lock_guard<std::mutex> lock(arm.m);
        q = arm.q;
        t = arm.stamp;
      }
      asee::OrganizedCloud c1, c2;
      world.render(q, 100 + k, width, height, c1, c2);
      sensor_msgs::PointCloud2 m1 = asee_ros::to_point_cloud2(c1, "cam1"), m2 = asee_ros::to_point_cloud2(c2, "cam2");
      m1.header.stamp = t;
      m2.header.stamp = t;
      chk.add_truth(t.toSec(), world.normal_probe(q));
      p1.publish(m1);
      p2.publish(m2);
      r.sleep();
    }
  });

  auto request = [&pr](const char* what) {
    std_msgs::String r;
    r.data = what;
    pr.publish(r);
  };
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.05);  // [N]
  ros::Rate rate(state_rate_hz);
  const ros::WallTime t0 = ros::WallTime::now();
  ros::Time last = ros::Time::now();
  const int joy_every = std::max(1, static_cast<int>(state_rate_hz / rate_hz));
  sensor_msgs::JointState js;
  // Named as asee_control_node's default ~joint_names, whichever arm this is.
  for (int i = 0; i < 7; ++i) js.name.push_back("panda_joint" + std::to_string(i + 1));
  js.position.resize(7);
  for (std::size_t k = 0; ros::ok(); ++k) {
    const ros::Time now = ros::Time::now();
    now_s = now.toSec();
    // The arm follows the command exactly (a kinematic arm), over the time that really passed.
    const double dt = std::min((now - last).toSec(), 0.05);
    last = now;
    chk.q += chk.qdot * dt;
    const double F = world.force(chk.q);
    if (F > chk.limits.force_cap) chk.fail("the skin's force reached " + std::to_string(F) + " N, above the cap");
    if (chk.phase != Phase::kStale) {  // the last phase: joint_states stop
      for (int i = 0; i < 7; ++i) js.position[static_cast<std::size_t>(i)] = chk.q(i);
      js.header.stamp = now;
      pq.publish(js);
      std::lock_guard<std::mutex> lock(arm.m);
      arm.q = chk.q;
      arm.stamp = now;
    }
    geometry_msgs::WrenchStamped w;
    w.header.stamp = now;
    w.header.frame_id = "probe";
    w.wrench.force.z = world.force_z(chk.q) + noise(rng);
    pw.publish(w);
    if (k % static_cast<std::size_t>(joy_every) == 0) {
      sensor_msgs::Joy j;
      j.header.stamp = now;
      j.axes.assign(joy_axes.begin(), joy_axes.end());
      pj.publish(j);
    }
    // The operator: "start" once the node has shown itself at home, "finish" after the scan,
    // "start" again after the return, then joint_states stop once it is landing.
    const bool home_state = asee_ros_test::starts_with(chk.last_state, "home ");
    if (chk.phase == Phase::kHome && chk.home_states >= 10 && k % 25 == 0) {
      if (home_state) {
        if (!chk.start_sent) chk.start_pose = world.pose(chk.q);  // the arm is at rest at home
        request("start");
        chk.start_sent = true;
      } else {
        chk.phase = Phase::kScanning;
        ROS_INFO("driver: started, state '%s'", chk.last_state.c_str());
      }
    }
    if (chk.phase == Phase::kScanning && chk.scanned()) {
      chk.phase = Phase::kFinishing;
      ROS_INFO("driver: scan checks passed (tilt %.2f deg, F %.2f N); finish",
               world.tilt(chk.q) * asee::kDegPerRad<double>, F);
    }
    if (chk.phase == Phase::kFinishing && !chk.returning_seen && k % 25 == 0) request("finish");
    if (chk.phase == Phase::kRestart) {
      if (chk.landing_again) {
        chk.phase = Phase::kStale;
        chk.stale_since = now_s;
        ROS_INFO("driver: landing again; joint_states stop");
      } else if (home_state && k % 25 == 0) {
        request("start");
      }
    }
    ros::spinOnce();
    if (!chk.failure.empty() || chk.phase == Phase::kDone) break;
    if (chk.phase == Phase::kStale && now_s - chk.stale_since > 2.0) chk.fail("no stale fault 2 s after joint_states stopped");
    if ((ros::WallTime::now() - t0).toSec() > timeout) {
      chk.fail("timeout after " + std::to_string(timeout) + " s: " + std::to_string(chk.normals) + " normals, " +
               std::to_string(chk.statuses) + " statuses, " + std::to_string(chk.twists) + " twists, steady " +
               std::to_string(chk.steady) + ", turning " + std::to_string(chk.turning) + ", tilt " +
               std::to_string(world.tilt(chk.q) * asee::kDegPerRad<double>) + " deg, F " + std::to_string(F) +
               " N, phase " + std::to_string(static_cast<int>(chk.phase)) + ", last state '" + chk.last_state + "'");
      break;
    }
    rate.sleep();
  }
  running = false;
  render.join();
  if (chk.failure.empty() && chk.returning_twists < 100)
    chk.fail("only " + std::to_string(chk.returning_twists) + " tip twists while returning");
  if (!chk.failure.empty() || chk.phase != Phase::kDone) {
    std::fprintf(stderr, "asee_ros_test_driver: FAIL: %s\n", chk.failure.empty() ? "interrupted" : chk.failure.c_str());
    return 1;
  }
  std::printf("asee_ros_test_driver: PASS (%s): home with zero commands; landing and scanning: %d normals within "
              "%.1f deg, %d statuses ok, %d twists, the probe turned onto the skin; returned to its start pose; "
              "stale joint_states: fault robot_state_stale %.3f s after the last one, command braked to zero; "
              "returning at up to %.4f m/s, %.4f rad/s (targets bounded by %.3f m/s, %.3f rad/s)\n",
              robot.name, chk.normals, chk.max_angle_deg, chk.statuses, chk.twists, chk.fault_at - chk.stale_since,
              chk.return_v, chk.return_w, chk.session.return_max_speed, chk.session.return_max_rot);
  return 0;
}
