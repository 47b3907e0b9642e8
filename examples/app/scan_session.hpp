// SPDX-License-Identifier: MIT
// ScanSession: the whole workflow scan of experiment_force.hpp (a forearm on a table, or a
// plane) with a FaultInjector on the loop's inputs and a SafetyMonitor on its outputs. The
// operator starts the scan, resets faults (after a short pause) and teleoperates: the joystick
// slides the probe back and forth along the arm and twists it a little, with feedback on the
// probe's pose as a sonographer would. Used by the fault tests and the soak.
// Example-side code, not part of the library.
#pragma once

#include "app/closed_loop.hpp"
#include "app/faults.hpp"
#include "app/safety_monitor.hpp"
#include "asee/pipeline/perception_settings.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>

namespace asee::app {

struct ScanSessionSettings {
  sim::RigSettings rig = small_rig();
  bool forearm = true;      ///< forearm on a table; false: a flat plane
  bool teleop = true;       ///< the operator slides and twists the probe while scanning
  double body_depth = 0.05; ///< the body this far below the tip at the start pose [m]
  double slide_amplitude = 0.06;  ///< teleop: back and forth along the arm, +- this [m]
  double slide_period = 24.0;     ///< [s]
  double twist_amplitude = 0.25;  ///< teleop: yaw about the probe axis, +- this [rad]
  double twist_period = 17.0;     ///< [s]
  double fault_reset_delay = 0.5; ///< the operator resets a fault after this long [s]
  /// Start pose [rad]; NaN in the first entry means the pipeline's home configuration.
  Eigen::Matrix<double, 7, 1> q_start = Eigen::Matrix<double, 7, 1>::Constant(std::numeric_limits<double>::quiet_NaN());
  std::uint64_t fault_seed = 7;
  /// A lighter perception profile than the library's defaults (4 mm voxels, SOR k = 50), whose
  /// statistical outlier removal would dominate the run time: the scenarios check the safety
  /// layer, not the estimator's accuracy. NaN / 0 keep the library's default.
  float voxel_leaf = 0.006f;  ///< [m]
  std::size_t sor_k = 20;     ///< [points]

  /// 106x60 depth images (D405 848x480 scaled by 1/8): a fraction of a second per scenario. The
  /// ideal world (old noise model, rigid skin, exact calibration): the scenarios check the safety
  /// layer, and the stereo model's sigma, set by the stream's focal length, would be 8x the
  /// D405's at this proxy resolution.
  static sim::RigSettings small_rig() {
    sim::RigSettings r = sim::RigSettings::ideal();
    r.width = 106;
    r.height = 60;
    return r;
  }
};

/// Compact per-frame record for checks after the run.
struct FrameSummary {
  double t = 0.0;  ///< [s]
  WorkflowState state = WorkflowState::kHome;
  bool normal_valid = false;
  double force_true = 0.0, force_measured = 0.0;  ///< [N]
  ControlFlags flags{};
  double max_qdot = 0.0;  ///< max |command_qdot_i| [rad/s]
};

class ScanSession {
 public:
  ScanSessionSettings settings;
  sim::SimRig rig;
  Pipeline<> pipe;
  MovableBody* body = nullptr;
  FaultInjector faults;
  std::unique_ptr<SafetyMonitor> monitor;
  std::unique_ptr<ClosedLoop> loop;
  std::vector<FrameSummary> frames;
  bool keep_frames = true;
  double t_contact = -1.0;  ///< first frame in scanning [s]

  explicit ScanSession(const ScanSessionSettings& s) : settings(s), rig(s.rig), faults(s.fault_seed) {
    PerceptionPipeline<>& pp = pipe.perception;
    if (s.voxel_leaf > 0.0f) {
      pp.voxel_grid.settings.leaf = s.voxel_leaf;
      // The region must still reach across voxels: the default's 2.25 voxel edges.
      float& reach = pp.estimator.tip.settings.connect_radius;
      reach = std::max(reach, 2.25f * s.voxel_leaf);
    }
    if (s.sor_k > 0) pp.outlier_removal.settings.k = s.sor_k;
    if (const std::string why = validate_perception(pp); !why.empty())
      throw std::invalid_argument("scan session: " + why);
    const Eigen::Matrix<double, 7, 1> q0 = std::isfinite(s.q_start(0)) ? s.q_start : pipe.workflow.settings.q_home;
    Eigen::Isometry3d start;
    rig.kinematics().forward(q0, start);
    const Eigen::Vector3d down = start.linear().col(2);
    body = &rig.scene.add<MovableBody>();
    Eigen::Isometry3d contact = start;
    contact.translation() += s.body_depth * down;
    if (s.forearm) {
      sim::ForearmGeometry arm;
      arm.length = 0.40;
      sim::add_forearm(body->parts, contact, 0.0, arm);
    } else {
      body->parts.add<sim::Plane>(contact.translation(), -down);
    }
    arm_origin_ = contact.translation();
    arm_x_ = contact.linear().col(0);
    arm_y_ = contact.linear().col(1);
    faults.body = body;
    faults.away_direction = down;
    rig.finish_scene();
    rig.reset(q0);
    loop = std::make_unique<ClosedLoop>(rig, pipe);
    monitor = std::make_unique<SafetyMonitor>(pipe.controller.settings(), pipe.workflow.settings, rig.settings().shaper);
    loop->before_step = [this](OrganizedCloud& c1, OrganizedCloud& c2, FrameInput& in) {
      faults.apply(rig.time(), c1, c2, in);
    };
    loop->on_robot_step = [this](const sim::SimRig& r) {
      faults.tick(r.time(), r.base_T_probe().translation());
      monitor->on_robot_step(r);
    };
    op_.script = [this](double t, FrameInput& in) { operate(t, in); };
  }

  /// Runs the loop until t_end [s] of simulated time.
  void run_until(double t_end) {
    loop->run_until(t_end, op_, [this](const FrameRecord& f) { record(f); });
  }

  /// Runs until the first contact (scanning) or t_max [s]; returns the contact time or -1.
  double run_to_contact(double t_max = 10.0) {
    while (t_contact < 0.0 && rig.time() < t_max) run_until(rig.time() + 0.25);
    return t_contact;
  }

  const SafetyCounts& counts() const { return monitor->counts(); }

  /// Frames with t in [t0, t1).
  std::vector<FrameSummary> window(double t0, double t1) const {
    std::vector<FrameSummary> w;
    for (const FrameSummary& f : frames)
      if (f.t >= t0 && f.t < t1) w.push_back(f);
    return w;
  }

 private:
  void operate(double t, FrameInput& in) {
    const WorkflowState s = pipe.state();
    if (s != WorkflowState::kFault) fault_since_ = -1.0;
    if (s == WorkflowState::kFault && fault_since_ < 0.0) fault_since_ = t;
    in.request.start = s == WorkflowState::kHome;
    in.request.reset_fault = s == WorkflowState::kFault && t - fault_since_ >= settings.fault_reset_delay;
    if (!settings.teleop || s != WorkflowState::kScanning || t_contact < 0.0 || t < t_contact + 1.0) return;
    // Slide target along the arm (sinusoid) and yaw target; proportional feedback on the pose.
    const double ts = t - t_contact - 1.0;
    const Eigen::Isometry3d T = rig.base_T_probe();
    const Eigen::Vector3d p = T.translation() - body->offset;
    const double x_goal = settings.slide_amplitude * std::sin(2.0 * kPi<double> * ts / settings.slide_period);
    const Eigen::Vector3d rel = p - arm_origin_;
    const Eigen::Vector3d v_des = 0.5 * ((x_goal - rel.dot(arm_x_)) * arm_x_ - rel.dot(arm_y_) * arm_y_);
    const TeleopSettings& tele = pipe.controller.settings().teleop;
    auto axis = [&](double v, double vmax) {  // inverse of the dead-zone map
      const double m = std::min(1.0, std::fabs(v) / vmax);
      return m < 1e-3 ? 0.0 : std::copysign(tele.dead_zone + (1.0 - tele.dead_zone) * m, v);
    };
    in.joystick.x = axis(v_des.dot(T.linear().col(0)), tele.max_slide_speed);
    in.joystick.y = axis(v_des.dot(T.linear().col(1)), tele.max_slide_speed);
    const double yaw_goal = settings.twist_amplitude * std::sin(2.0 * kPi<double> * ts / settings.twist_period);
    const Eigen::Vector3d xp = T.linear().col(0);
    const double yaw = std::atan2(xp.dot(arm_y_), xp.dot(arm_x_));
    in.joystick.twist = axis(1.0 * (yaw_goal - yaw), tele.max_twist_rate);
  }

  void record(const FrameRecord& f) {
    monitor->on_frame(f);
    if (f.state == WorkflowState::kScanning && t_contact < 0.0) t_contact = f.t;
    if (!keep_frames) return;
    FrameSummary s;
    s.t = f.t;
    s.state = f.state;
    s.normal_valid = f.out->perception && f.out->perception->estimate.valid();
    s.force_true = f.force_true;
    s.force_measured = f.force_measured;
    s.flags = f.out->control.flags;
    s.max_qdot = f.out->qdot.cwiseAbs().maxCoeff();
    frames.push_back(s);
  }

  Operator op_;
  Eigen::Vector3d arm_origin_ = Eigen::Vector3d::Zero(), arm_x_ = Eigen::Vector3d::UnitX(),
                  arm_y_ = Eigen::Vector3d::UnitY();
  double fault_since_ = -1.0;
};

}  // namespace asee::app
