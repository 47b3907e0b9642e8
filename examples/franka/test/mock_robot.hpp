// SPDX-License-Identifier: MIT
// Robot side of the MockServer test: what the arm reports over libfranka's UDP protocol
// (research_interface::robot::RobotState) while it executes the commands it receives.
//   - Kinematics: asee's DH table (the robot's own is the same), end effector F_T_EE = F_T_NE
//     NE_T_EE with NE_T_EE from Robot::setEE, so O_T_EE only agrees with asee's probe tip once
//     the example has set the EE; F_T_NE starts as a Franka Hand's nominal EE.
//   - Motion: Cartesian commands through the undamped minimum-norm inverse (arm_plant.hpp),
//     joint commands integrated; O_dP_EE_c / O_ddP_EE_c and dq_d / ddq_d are the last received
//     command and its finite difference, as libfranka's limiter expects them.
//   - Contact: a 1 N/mm skin patch (arm_plant.hpp). K_F_ext_hat_K carries libfranka's sign
//     (robot_state.h: forces the robot applies to the environment are positive): the opposite
//     of the skin's force on the probe, in K. Its estimate is never exactly zero (a little
//     deterministic noise, 0.02 N), as on a real arm.
//   - Perception stand-in: every 33 ms the skin normal in the probe frame and eq. (4)'s
//     min(d_z) from the probe's pose and the patch (synthetic: perception is not under test).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include <research_interface/robot/rbk_types.h>

#include "asee/session/perception_mailbox.hpp"
#include "asee_franka/robot_state_input.hpp"
#include "test/arm_plant.hpp"

namespace asee_franka_test {

namespace ri = research_interface::robot;

class MockRobot {
 public:
  MockRobot(const Vector7& q0, const SkinSpring& skin, double d_threshold)
      : arm_(Eigen::Isometry3d::Identity(), q0), skin_(skin), d_threshold_(d_threshold) {
    F_T_NE_ = Eigen::Isometry3d::Identity();  // Franka Hand: 0.1034 m along z, -45 deg about z
    F_T_NE_.translate(Eigen::Vector3d(0, 0, 0.1034));
    F_T_NE_.rotate(Eigen::AngleAxisd(-0.785398163397448, Eigen::Vector3d::UnitZ()));
    set_ne_T_ee(Eigen::Isometry3d::Identity());
  }

  void set_ne_T_ee(const Eigen::Isometry3d& ne_T_ee) {
    NE_T_EE_ = ne_T_ee;
    arm_ = ArmPlant(F_T_NE_ * NE_T_EE_, arm_.q());
  }
  void set_ee_T_k(const Eigen::Isometry3d& ee_T_k) { EE_T_K_ = ee_T_k; }
  const ArmPlant& arm() const { return arm_; }
  const SkinSpring& skin() const { return skin_; }

  /// One 1 ms period of a received command.
  void apply(const ri::MotionGeneratorCommand& c, bool cartesian) {
    Vector7 qd;
    if (cartesian) {
      const Vector6 V = Eigen::Map<const Vector6>(c.O_dP_EE_c.data());
      qd = arm_.joint_velocity_of(V);
      for (int i = 0; i < 6; ++i) {
        dP_acc_[i] = (c.O_dP_EE_c[i] - dP_[i]) / 1e-3;
        dP_[i] = c.O_dP_EE_c[i];
      }
    } else {
      qd = Eigen::Map<const Vector7>(c.dq_c.data());
    }
    for (int i = 0; i < 7; ++i) {
      ddq_d_[i] = (qd(i) - dq_d_[i]) / 1e-3;
      dq_d_[i] = qd(i);
    }
    arm_.apply_joint_velocity(qd, 1e-3);
  }

  /// Force of the skin along the probe z axis [N] (> 0 pressing), the truth to compare with.
  double true_force_z() const {
    const Eigen::Isometry3d T = arm_.base_T_tip();
    return -skin_.force_on_probe_base(T.translation()).dot(T.linear().col(2));
  }

  ri::RobotState state(std::uint64_t id, ri::RobotMode mode, ri::MotionGeneratorMode mg, ri::ControllerMode cm) const {
    ri::RobotState s{};
    s.message_id = id;
    const Eigen::Isometry3d O_T_EE = arm_.base_T_tip();
    s.O_T_EE = asee_franka::column_major_of(O_T_EE);
    s.O_T_EE_d = s.O_T_EE;
    s.O_T_EE_c = s.O_T_EE;
    s.F_T_NE = asee_franka::column_major_of(F_T_NE_);
    s.NE_T_EE = asee_franka::column_major_of(NE_T_EE_);
    s.F_T_EE = asee_franka::column_major_of(F_T_NE_ * NE_T_EE_);
    s.EE_T_K = asee_franka::column_major_of(EE_T_K_);
    for (int i = 0; i < 7; ++i) {
      s.q[i] = s.q_d[i] = arm_.q()(i);
      s.dq[i] = s.dq_d[i] = dq_d_[i];
      s.ddq_d[i] = ddq_d_[i];
    }
    s.O_dP_EE_c = dP_;
    s.O_dP_EE_d = dP_;
    s.O_ddP_EE_c = dP_acc_;
    // The wrench the robot applies on the environment (libfranka's sign), at K.
    const Eigen::Vector3d f_robot_base = -skin_.force_on_probe_base(O_T_EE.translation());
    const Eigen::Matrix3d O_R_K = O_T_EE.linear() * EE_T_K_.linear();
    const Eigen::Vector3d f_K = O_R_K.transpose() * f_robot_base;
    for (int i = 0; i < 6; ++i) {
      const double noise = 0.02 * std::sin(0.7 * double(id) + 1.3 * i);
      s.K_F_ext_hat_K[i] = (i < 3 ? f_K(i) : 0.0) + noise;
      s.O_F_ext_hat_K[i] = (i < 3 ? f_robot_base(i) : 0.0) + noise;
    }
    s.robot_mode = mode;
    s.motion_generator_mode = mg;
    s.controller_mode = cm;
    s.control_command_success_rate = 1.0;
    return s;
  }

  /// The perception stand-in at robot time t [s].
  asee::PerceptionSnapshot perception(double t, std::uint64_t frame) const {
    asee::PerceptionSnapshot p;
    const Eigen::Isometry3d T = arm_.base_T_tip();
    const Eigen::Vector3d z = T.linear().col(2), tip = T.translation();
    const Eigen::Vector3d n_probe = T.linear().transpose() * (-skin_.normal_out);  // into the body: z >= 0
    p.result.estimate.status = asee::Status::kOk;
    p.result.estimate.normal_probe = n_probe.cast<float>();
    p.result.estimate.normal_cam1 = n_probe.cast<float>();
    p.result.estimate.points_in_roi = p.result.estimate.points_used = 500;
    p.result.counts.cam1_in = p.result.counts.cam2_in = 20000;
    p.result.counts.after_outlier_removal = 3000;
    // eq. (4): the skin's depth along the probe axis, measured from cam1 (d~ behind the tip).
    const double along = skin_.normal_out.dot(skin_.point - tip) / skin_.normal_out.dot(z);
    p.result.near_dz = static_cast<float>(d_threshold_ + along);
    p.cam1_stamp = p.cam2_stamp = t;
    p.frame = frame;
    return p;
  }

 private:
  ArmPlant arm_;
  SkinSpring skin_;
  double d_threshold_;
  Eigen::Isometry3d F_T_NE_, NE_T_EE_ = Eigen::Isometry3d::Identity(), EE_T_K_ = Eigen::Isometry3d::Identity();
  std::array<double, 7> dq_d_{}, ddq_d_{};
  std::array<double, 6> dP_{}, dP_acc_{};
};

}  // namespace asee_franka_test
