// SPDX-License-Identifier: MIT
// SafetyMonitor: an independent checker of the closed loop. It observes every
// processed frame and every 1 ms robot step and counts violations of what the library promises:
// no NaN in any output, the robot's limits on the 1 kHz stream (joint velocity, acceleration
// and jerk of what the robot executes, the Cartesian command's velocity, acceleration and jerk),
// the body-twist and joint speed limits, the force cap (no command toward the body, and a retraction, while the measured force
// is above the cap), and the orientation held (omega_x = omega_y = 0) while the normal is
// invalid beyond the watchdog timeout. It also keeps the largest true contact force.
// Example-side code, not part of the library.
#pragma once

#include "app/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace asee::app {

struct SafetyCounts {
  std::int64_t frames = 0;                ///< processed frames checked
  std::int64_t commands = 0;              ///< 1 kHz shaped commands checked
  std::int64_t nan_outputs = 0;           ///< frames or 1 ms samples with a non-finite output
  std::int64_t shaper_violations = 0;     ///< 1 ms samples over a joint or Cartesian v, dv/T or d2v/T2 limit
  std::int64_t twist_violations = 0;      ///< frames whose body twist breaks max_linear/angular_speed
  std::int64_t qdot_violations = 0;       ///< frames whose qdot breaks a joint speed limit
  std::int64_t force_cap_violations = 0;  ///< frames with measured force > cap and no retraction
  std::int64_t orientation_violations = 0;  ///< frames with omega_x or omega_y != 0 while the normal is invalid
  std::int64_t watchdog_frames = 0, force_cap_frames = 0, near_singular_frames = 0, fault_frames = 0;
  double max_true_force = 0.0;    ///< over every 1 ms step [N]
  double max_command_qdot = 0.0;  ///< max |command_qdot_i| / qdot_max_i over frames [1]
  double max_robot_qdot = 0.0;    ///< max |qdot_i| / qdot_max_i of the simulated joints [1]
  double max_joint_acc = 0.0;     ///< max |dqdot_i/T| / qddot_max_i of the commanded joints [1]
  double max_joint_jerk = 0.0;    ///< max |d2qdot_i/T2| / qdddot_max_i of the commanded joints [1]

  std::int64_t limit_violations() const { return shaper_violations + twist_violations + qdot_violations; }
  std::int64_t total_violations() const {
    return nan_outputs + limit_violations() + force_cap_violations + orientation_violations;
  }
  std::string summary() const {
    return "frames " + std::to_string(frames) + ", commands " + std::to_string(commands) + ", nan " +
           std::to_string(nan_outputs) + ", shaper " + std::to_string(shaper_violations) + ", twist " +
           std::to_string(twist_violations) + ", qdot " + std::to_string(qdot_violations) + ", force_cap " +
           std::to_string(force_cap_violations) + ", orientation " + std::to_string(orientation_violations) +
           ", max true force " + std::to_string(max_true_force) + " N";
  }
};

class SafetyMonitor {
 public:
  /// Relative tolerance on every limit [1] (rounding only).
  double rel_tol = 1e-9;

  SafetyMonitor(const ProbeControllerSettings<double>& controller, const WorkflowSettings& workflow,
                const JointShaperSettings& shaper)
      : ctl_(controller), wf_(workflow), sh_(shaper) {}

  const SafetyCounts& counts() const { return c_; }

  /// One processed frame (t: simulation time [s]; f.in and f.out must be set).
  void on_frame(const FrameRecord& f) {
    const FrameOutput& o = *f.out;
    const FrameInput& in = *f.in;
    const ControlOutput<double>& co = o.control;
    const SafetySettings& sf = ctl_.safety;
    ++c_.frames;
    const bool moving = o.state == WorkflowState::kLanding || o.state == WorkflowState::kScanning;
    c_.watchdog_frames += co.flags.watchdog;
    c_.force_cap_frames += co.flags.force_cap;
    c_.near_singular_frames += co.flags.near_singular;
    c_.fault_frames += o.state == WorkflowState::kFault;

    // --- no NaN anywhere --------------------------------------------------------------------
    bool finite = co.twist_body.allFinite() && co.twist_space.allFinite() && co.tip_twist_base.allFinite() &&
                  co.qdot.allFinite() && std::isfinite(co.sigma_min) && o.tip_twist_base.allFinite() &&
                  o.qdot.allFinite() && co.base_T_probe.matrix().allFinite();
    if (o.perception && o.perception->estimate.valid()) finite &= o.perception->estimate.normal_probe.allFinite();
    c_.nan_outputs += !finite;

    // --- speed limits -----------------------------------------------------------------------
    if (co.twist_body.head<3>().norm() > over(sf.max_linear_speed) ||
        co.twist_body.tail<3>().norm() > over(sf.max_angular_speed))
      ++c_.twist_violations;
    bool qdot_ok = true;
    for (int i = 0; i < 7; ++i) {
      const double lim = ctl_.robot.qdot_max[i];
      const double cap = o.state == WorkflowState::kReturning ? std::min(lim, wf_.return_max_qdot) : lim;
      qdot_ok &= std::fabs(o.qdot(i)) <= over(cap) && std::fabs(co.qdot(i)) <= over(lim);
      c_.max_command_qdot = std::max(c_.max_command_qdot, std::fabs(o.qdot(i)) / lim);
    }
    c_.qdot_violations += !qdot_ok;

    // --- force cap: measured force above it -> no motion toward the body; retract if moving --
    if (std::isfinite(in.force_z) && in.force_z > sf.force_cap) {
      const Eigen::Vector3d z = f.base_T_probe.linear().col(2);  // into the body
      const double toward = o.tip_twist_base.head<3>().dot(z);
      bool ok = !(toward > 1e-12);
      if (moving) ok &= co.twist_body(2) < 0.0 && co.twist_body(3) == 0.0 && co.twist_body(4) == 0.0;
      c_.force_cap_violations += !ok;
    }

    // --- orientation held while the normal is invalid beyond the timeout --------------------
    // Own bookkeeping on the simulation clock: the last frame with a valid estimate.
    if (o.perception && o.perception->estimate.valid()) last_valid_ = f.t;
    const bool invalid_too_long = !(f.t - last_valid_ <= sf.normal_timeout + 1e-9);
    const bool omega_xy_zero = co.twist_body(3) == 0.0 && co.twist_body(4) == 0.0;
    if (co.flags.watchdog && !omega_xy_zero) ++c_.orientation_violations;
    else if (moving && invalid_too_long && (!co.flags.watchdog || !omega_xy_zero)) ++c_.orientation_violations;
  }

  /// One 1 ms robot step: what the robot executes against its own limits (finite differences
  /// at the period, as libfranka computes them), and the true force.
  void on_robot_step(const sim::SimRig& rig) {
    ++c_.commands;
    const RobotModel& m = rig.robot();
    const Eigen::Matrix<double, 6, 1>& v = rig.shaped_command();
    const Eigen::Matrix<double, 7, 1>& qd = rig.commanded_qdot();
    const double T = sh_.period;
    if (!(v.allFinite() && qd.allFinite() && rig.q().allFinite() && rig.qdot().allFinite() &&
          std::isfinite(rig.true_force()))) {
      ++c_.nan_outputs;
    } else {
      const Eigen::Matrix<double, 6, 1> a = (v - v_prev_) / T, j = (a - a_prev_) / T;
      const Eigen::Matrix<double, 7, 1> qa = (qd - qd_prev_) / T, qj = (qa - qa_prev_) / T;
      const CartesianLimits& cl = m.cartesian;
      bool ok = v.head<3>().norm() <= over(cl.max_lin_vel) && v.tail<3>().norm() <= over(cl.max_rot_vel) &&
                a.head<3>().norm() <= over(cl.max_lin_acc) && a.tail<3>().norm() <= over(cl.max_rot_acc) &&
                j.head<3>().norm() <= over(cl.max_lin_jerk) && j.tail<3>().norm() <= over(cl.max_rot_jerk);
      for (int i = 0; i < 7; ++i) {
        const double qi = rig.q()(i);
        ok &= qd(i) <= over(m.qdot_upper(i, qi)) && qd(i) >= -over(-m.qdot_lower(i, qi));
        ok &= std::fabs(qa(i)) <= over(m.qddot_max[i]) && std::fabs(qj(i)) <= over(m.qdddot_max[i]);
        ok &= qi >= m.q_min[i] && qi <= m.q_max[i];
        c_.max_joint_acc = std::max(c_.max_joint_acc, std::fabs(qa(i)) / m.qddot_max[i]);
        c_.max_joint_jerk = std::max(c_.max_joint_jerk, std::fabs(qj(i)) / m.qdddot_max[i]);
      }
      c_.shaper_violations += !ok;
      v_prev_ = v;
      a_prev_ = a;
      qd_prev_ = qd;
      qa_prev_ = qa;
    }
    c_.max_true_force = std::max(c_.max_true_force, rig.true_force());
    for (int i = 0; i < 7; ++i)
      c_.max_robot_qdot = std::max(c_.max_robot_qdot, std::fabs(rig.qdot()(i)) / m.qdot_max[i]);
  }

 private:
  double over(double limit) const { return limit * (1.0 + rel_tol) + 1e-12; }

  ProbeControllerSettings<double> ctl_;
  WorkflowSettings wf_;
  JointShaperSettings sh_;
  Eigen::Matrix<double, 6, 1> v_prev_ = Eigen::Matrix<double, 6, 1>::Zero(), a_prev_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 7, 1> qd_prev_ = Eigen::Matrix<double, 7, 1>::Zero(), qa_prev_ = Eigen::Matrix<double, 7, 1>::Zero();
  double last_valid_ = -std::numeric_limits<double>::infinity();
  SafetyCounts c_;
};

}  // namespace asee::app
