// SPDX-License-Identifier: MIT
// The simulated A-SEE 2.0 rig: an arm (a Franka Panda by default, the library's kinematics) carrying the probe and
// two D405s at the A-SEE 2.0 geometry (rig.json), a tissue contact model, and the 1 kHz robot
// side: the integrator's 1 kHz JointSpaceShaper stream, executed as a Franka does (a Cartesian
// command through its own undamped inverse, a joint command as given) with a first-order lag.
// The world frame is the robot base. Example-side code, not part of the library.
#pragma once

#include "sim/calibration_error.hpp"
#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"
#include "sim/skin.hpp"

#include <asee/control/joint_space_shaper.hpp>
#include <asee/robot/serial_kinematics.hpp>
#include <asee/control/pseudoinverse.hpp>
#include <asee/core/asee2_rig.hpp>
#include <asee/robot/robot_model.hpp>

#include <thread>

namespace asee::sim {

struct RigSettings {
  int width = 848, height = 480;  ///< depth image size [px]
  D405Noise noise{};               ///< the D405's depth noise (sim/d405_noise.hpp)
  double period = 0.001;           ///< robot-side period [s] (libfranka: 1 kHz)
  double robot_lag = 0.015;        ///< time constant of the joints following the command [s]
  double tissue_stiffness = 1000;  ///< [N/m] (1 N/mm; skin is 0.2-5 N/mm)
  double tissue_damping = 2.0;     ///< [N s/m]
  bool skin_deforms = true;        ///< the skin dimples under the probe (sim/skin.hpp); false: rigid
  double indentation_radius = 0.015;  ///< where the dimple has faded to 0 [m]
  CalibrationErrorSettings calibration{};  ///< what the pipeline is told differs from the truth
  double force_noise = 0.15;       ///< white noise on the force reading [N]
  RobotModel robot = panda_model();  ///< the arm: its kinematics, and the limits the stream and the checks use
  CommandPath path = CommandPath::kCartesianVelocity;  ///< the interface the 1 kHz stream feeds
  JointShaperSettings shaper{};      ///< the 1 kHz stream's shares of the arm's limits
  Eigen::Isometry3d cam1_T_cam2 = asee2::cam1_T_cam2<double>();
  Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>();
  Eigen::Isometry3d flange_T_probe = asee2::flange_T_probe<double>();
  ProbeBody probe{};
  std::uint64_t seed = 1;

  /// The simulator before the D405-faithful rig: white k_z = 0.002 noise, rigid skin, perfect
  /// calibration.
  static RigSettings ideal() { return RigSettings{}.make_ideal(); }
  /// Turns these settings into the ideal world (noise model, skin, calibration; the rest kept).
  RigSettings& make_ideal() {
    const bool on = noise.enabled;
    noise = D405Noise::legacy();
    noise.enabled = on;
    skin_deforms = false;
    calibration.enabled = false;
    return *this;
  }
};

class SimRig {
 public:
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Vector7 = Eigen::Matrix<double, 7, 1>;

  Scene scene;  ///< the body surfaces, in the base frame; the probe box is added by the rig

  explicit SimRig(const RigSettings& s = {})
      : s_(s), calibrated_(calibrated_rig(s.cam1_T_cam2, s.cam1_T_probe, s.flange_T_probe, s.calibration)), rng_(s.seed) {
    kin_ = SerialKinematics<double>(s.robot.kinematics, s.flange_T_probe);
    ProbeControllerSettings<double> arm;  // the arm, the tool and the path, as a controller has them
    arm.robot = s.robot;
    arm.flange_T_probe = s.flange_T_probe;
    arm.path = s.path;
    shaper_.configure(arm, s.shaper);
    for (DepthCamera* c : {&cam1_, &cam2_}) {
      c->intrinsics = d405_intrinsics(s.width, s.height);
      c->noise = s.noise;
    }
  }
  /// The simulated truth.
  const RigSettings& settings() const { return s_; }
  /// The rig as the pipeline knows it (its calibration error included): give the pipeline this.
  const CalibratedRig& calibrated() const { return calibrated_; }

  /// Adds the probe body; call after adding the body surfaces.
  void finish_scene() {
    probe_surface_ = static_cast<int>(scene.size());
    probe_box_ = &add_probe_body(scene, base_T_probe(), s_.probe);
    scene.dimple.probe_surface = probe_surface_;
  }
  int probe_surface() const { return probe_surface_; }

  void reset(const Vector7& q) {
    q_ = q;
    qdot_.setZero();
    shaper_.reset();
    target_.setZero();
    qdot_cmd_.setZero();
    time_ = 0.0;
    update_contact(true);
  }

  /// The command to follow: probe-tip velocity in the base frame, [v; w] [m/s, rad/s].
  void set_command(const Vector6& tip_twist_base) { target_ = tip_twist_base.allFinite() ? tip_twist_base : Vector6::Zero(); }

  /// One robot period: the 1 kHz stream at the measured joints, executed as the robot does (a
  /// Cartesian command through the undamped J^+, a joint command as given), the joints
  /// following with a first-order lag; integrate, update the contact force.
  void step() {
    shaper_.set_target_tip_twist(target_);
    JointShaperOutput o;
    shaper_.step(q_, o);
    shaped_ = o.tip_twist_base;
    if (s_.path == CommandPath::kCartesianVelocity) {
      Eigen::Matrix<double, 6, 7> J;
      Eigen::Isometry3d T;
      kin_.jacobian(q_, J, T);
      Eigen::Matrix<double, 7, 6> Jp;
      pseudoinverse(J, Jp);  // the robot's own inverse: no damping
      qdot_cmd_ = Jp * shaped_;
    } else {
      qdot_cmd_ = o.qdot;
    }
    qdot_ += (qdot_cmd_ - qdot_) * (s_.period / (s_.robot_lag + s_.period));
    q_ += qdot_ * s_.period;
    time_ += s_.period;
    update_contact(false);
  }

  /// Renders both cameras at the current pose (in parallel), each cloud in its own frame.
  void render(OrganizedCloud& cam1, OrganizedCloud& cam2) { render_posed(base_T_probe(), contact_.depth, cam1, cam2); }

  /// Renders both cameras with the probe held still at `base_T_probe` (also moves the probe body
  /// and the dimple it presses).
  void render_at(const Eigen::Isometry3d& base_T_probe, OrganizedCloud& cam1, OrganizedCloud& cam2) {
    render_posed(base_T_probe, contact_at(base_T_probe, 0.0).depth, cam1, cam2);
  }

  /// The skin's contact with the probe at base_T_probe: its rigid penetration p [m] changing at
  /// rate [m/s] through sim::indentation, the one function the force and the dimple share.
  Indentation contact_at(const Eigen::Isometry3d& base_T_probe, double rate, double* penetration_out = nullptr) const {
    const Eigen::Vector3d z = base_T_probe.linear().col(2), tip = base_T_probe.translation();
    Hit hit;
    const double back = 0.1;
    double p = -1.0;
    if (scene.intersect_rigid(tip - back * z, z, hit, 1e-9, probe_surface_)) p = back - hit.t;
    if (penetration_out) *penetration_out = p;
    return indentation(p, rate, s_.tissue_stiffness, s_.tissue_damping);
  }

  /// The dimple depth at the tip now [m] (F / k; 0 on rigid skin).
  double indentation_depth() const { return s_.skin_deforms ? contact_.depth : 0.0; }

 private:
  void render_posed(const Eigen::Isometry3d& base_T_probe, double dimple_depth, OrganizedCloud& cam1,
                    OrganizedCloud& cam2) {
    set_dimple(base_T_probe, dimple_depth);
    if (probe_box_) {
      Eigen::Isometry3d probe_T_box = Eigen::Isometry3d::Identity();
      probe_T_box.translation() = Eigen::Vector3d(0.0, 0.0, -s_.probe.half_extents.z());
      probe_box_->set_pose(base_T_probe * probe_T_box);
    }
    const Eigen::Isometry3d base_T_cam1 = base_T_probe * s_.cam1_T_probe.inverse();
    const Eigen::Isometry3d base_T_cam2 = base_T_cam1 * s_.cam1_T_cam2;
    std::mt19937_64 r1(rng_()), r2(rng_());
    std::thread t([&] { cam2_.render_cloud(scene, base_T_cam2, cam2, r2); });
    cam1_.render_cloud(scene, base_T_cam1, cam1, r1);
    t.join();
  }

  void set_dimple(const Eigen::Isometry3d& base_T_probe, double depth) {
    scene.dimple.world_T_probe = base_T_probe;
    scene.dimple.depth = s_.skin_deforms ? depth : 0.0;
    scene.dimple.radius = s_.indentation_radius;
    scene.dimple.probe_surface = probe_surface_;
  }

 public:

  /// The exact surface both cameras see with the probe at base_T_probe (no noise, no dropouts,
  /// the probe body left out), in cam1's frame [m]: the ground truth of expt. A3.
  void render_truth(const Eigen::Isometry3d& base_T_probe, std::vector<Eigen::Vector3f>& truth_cam1) {
    const Eigen::Isometry3d base_T_cam1 = base_T_probe * s_.cam1_T_probe.inverse();
    set_dimple(base_T_probe, contact_at(base_T_probe, 0.0).depth);  // the skin as render_at sees it
    truth_cam1.clear();
    DepthCamera exact = cam1_;
    exact.noise.enabled = false;
    std::vector<std::uint16_t> depth;
    std::vector<int> ids;
    std::mt19937_64 r(0);
    OrganizedCloud cloud;
    DepthToCloud<std::uint16_t> d2c;
    d2c.settings.intrinsics = exact.intrinsics;
    for (int c = 0; c < 2; ++c) {
      const Eigen::Isometry3d cam1_T_cam = c == 0 ? Eigen::Isometry3d::Identity() : s_.cam1_T_cam2;
      exact.render(scene, base_T_cam1 * cam1_T_cam, depth, r, &ids);
      d2c.apply(depth.data(), depth.size(), cloud);
      for (std::size_t i = 0; i < cloud.points.size(); ++i) {
        if (ids[i] < 0 || ids[i] == probe_surface_ || !cloud.points[i].allFinite()) continue;
        truth_cam1.push_back((cam1_T_cam.cast<float>() * cloud.points[i]));
      }
    }
  }

  Eigen::Isometry3d base_T_probe() const {
    Eigen::Isometry3d T;
    kin_.forward(q_, T);
    return T;
  }
  const Vector7& q() const { return q_; }
  const Vector7& qdot() const { return qdot_; }
  /// The 1 kHz Cartesian command sent this period, [v; w] [m/s, rad/s].
  const Vector6& shaped_command() const { return shaped_; }
  /// The joint velocities the robot was commanded this period (its inverse of the Cartesian
  /// command, or the joint command) [rad/s], before the lag.
  const Vector7& commanded_qdot() const { return qdot_cmd_; }
  const RobotModel& robot() const { return shaper_.model(); }
  double time() const { return time_; }
  double true_force() const { return force_; }
  /// The force sensor: true force plus its zero offset (calibration error) and white noise [N].
  double measured_force() { return force_ + calibrated_.force_zero_offset + s_.force_noise * gauss_(rng_); }
  /// Penetration of the tip into the body along the probe axis [m] (<= 0: no contact).
  double penetration() const { return depth_; }
  const SerialKinematics<double>& kinematics() const { return kin_; }

 private:
  // Contact along the probe axis: cast from 10 cm behind the tip along +z (probe ignored).
  // The force and the dimple both from sim::indentation.
  void update_contact(bool first) {
    const Eigen::Isometry3d T = base_T_probe();
    double p = -1.0;
    contact_at(T, 0.0, &p);
    const double rate = first ? 0.0 : (p - depth_) / s_.period;
    depth_ = p;
    contact_ = indentation(p, rate, s_.tissue_stiffness, s_.tissue_damping);
    force_ = contact_.force;
    set_dimple(T, contact_.depth);
  }

  RigSettings s_;
  CalibratedRig calibrated_;
  Indentation contact_;
  SerialKinematics<double> kin_;
  JointSpaceShaper<double> shaper_;
  DepthCamera cam1_, cam2_;
  Box* probe_box_ = nullptr;
  int probe_surface_ = -1;
  Vector7 q_ = Vector7::Zero(), qdot_ = Vector7::Zero(), qdot_cmd_ = Vector7::Zero();
  Vector6 target_ = Vector6::Zero(), shaped_ = Vector6::Zero();
  double time_ = 0.0, force_ = 0.0, depth_ = -1.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

}  // namespace asee::sim
