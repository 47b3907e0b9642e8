// SPDX-License-Identifier: MIT
// The sweep's scenario: a seeded start pose, a skin plane placed relative to it, and ~7 s of
// the library's control stack driving the test-side arm (safety/arm_model.hpp):
//   30 Hz  ProbeController::update (true normal in the probe frame + small noise, the spring's
//          force along probe z, near_dz = camera 1's depth to the skin along its own z axis)
//   1 kHz  JointSpaceShaper::step at the arm's joints -> the command of the chosen interface
//   1 kHz  ArmModel executes it (KDL + undamped minimum-norm inverse) and checks it.
// Timeline: landing from 1 cm above the skin with the probe 30 deg off the normal, holding
// 3.5 N, a joystick slide [3.0, 4.5) s, a twist [4.5, 5.5) s, then rest to the end (7 s).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "asee/control/joint_space_shaper.hpp"
#include "asee/control/probe_controller.hpp"
#include "asee/core/asee2_rig.hpp"
#include "asee/robot/robot_model.hpp"
#include "safety/arm_model.hpp"
#include "safety/reachability.hpp"

namespace asee_test::safety {

/// Families of start poses (index i of the sweep: family_of(i)).
enum class Family : int { kWorkspace = 0, kElbow, kShoulder, kWrist, kJointLimit, kFamilies };

inline const char* family_name(Family f) {
  switch (f) {
    case Family::kWorkspace: return "workspace";
    case Family::kElbow: return "elbow";
    case Family::kShoulder: return "shoulder";
    case Family::kWrist: return "wrist";
    case Family::kJointLimit: return "joint_limit";
    default: return "?";
  }
}

/// 3/8 anywhere in the workspace, 1/8 each near the elbow, shoulder and wrist singularities,
/// 2/8 within 5 deg of a joint limit.
inline Family family_of(int i) {
  switch (i % 8) {
    case 3: return Family::kElbow;
    case 4: return Family::kShoulder;
    case 5: return Family::kWrist;
    case 6:
    case 7: return Family::kJointLimit;
    default: return Family::kWorkspace;
  }
}

/// The joint ranges less this [rad] hold the aligned poses the settling goal counts.
constexpr double kAlignedMargin = 0.06;

struct SweepSettings {
  int runs = 200;
  double duration = 7.0;            ///< [s]
  double control_rate = 30.0;       ///< [Hz]
  double tilt = 30.0 * kDeg;        ///< start: probe axis to skin normal [rad]
  double clearance = 0.01;          ///< start: tip above the skin along the normal [m]
  double stiffness = 1000.0;        ///< skin [N/m]
  double normal_noise = 0.003;      ///< per component of the unit normal [-] (~0.2 deg)
  double force_noise = 0.02;        ///< [N]
  double settle_tol = 1.0 * kDeg;   ///< [rad]
  double settle_hold = 1.0;         ///< the error stays <= settle_tol for this long at the end [s]
  double slide_begin = 3.0, twist_begin = 4.5, rest_begin = 5.5;  ///< joystick schedule [s]
  double joy_x = 0.8, joy_y = -0.5, joy_twist = 0.8;               ///< deflections [-]
  double min_tip_height = 0.05;     ///< start poses: tip above the base plane [m]
};

/// Fixed seed of run i for one robot (never clock-seeded). The same starts for both paths.
inline std::uint64_t run_seed(const char* robot, int i) {
  const std::uint64_t salt = std::strcmp(robot, "fr3") == 0 ? 0xF3ULL : std::strcmp(robot, "panda") == 0 ? 0x9A7DAULL : 0x11A7AULL;
  return 0x5EEDA5EEULL ^ (salt * 0x9E3779B97F4A7C15ULL) ^ static_cast<std::uint64_t>(i);
}

struct StartPose {
  Family family = Family::kWorkspace;
  Vector7 q = Vector7::Zero();
  int near_joint = -1;           ///< kJointLimit: the joint placed near its limit
  Eigen::Vector3d tilt_dir_probe = Eigen::Vector3d::UnitX();  ///< skin normal leans this way (probe frame)
};

/// Draws run i's start: family rule for the special joints, the rest uniform within 5 deg of
/// the limits; redrawn (same generator) until the tip is above min_tip_height.
inline StartPose sample_start(const asee::RobotModel& m, int i, const SweepSettings& s, KdlArm& arm) {
  std::mt19937_64 rng(run_seed(m.name, i));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const auto uni = [&](double a, double b) { return a + (b - a) * u01(rng); };
  const double m5 = 5.0 * kDeg;
  StartPose p;
  p.family = family_of(i);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    for (int j = 0; j < 7; ++j) p.q(j) = uni(m.q_min[j] + m5, m.q_max[j] - m5);
    switch (p.family) {
      case Family::kElbow:  // within 5 deg of the stretched elbow
        p.q(3) = elbow_singular_q4() + uni(-m5, m5);
        break;
      case Family::kShoulder:  // joints 1 and 3 aligned (q2 ~ 0), q3 ~ +-pi/2
        p.q(1) = uni(-m5, m5);
        p.q(2) = (u01(rng) < 0.5 ? -kPi / 2 : kPi / 2) + uni(-m5, m5);
        break;
      case Family::kWrist: {  // joints 5 and 7 parallel (sin q6 = 0): q6 ~ pi, or ~ 0, where reachable
        const bool zero = m.q_max[5] < kPi + m5 || (m.q_min[5] < 0.0 && u01(rng) < 0.5);
        p.q(5) = zero ? uni(std::max(m.q_min[5] + 0.1 * kDeg, -m5), m5) : kPi + uni(-m5, m5);
        break;
      }
      case Family::kJointLimit: {  // one joint (two for odd i) within 5 deg of a limit
        const int n = (i & 1) ? 2 : 1;
        for (int k = 0; k < n; ++k) {
          const int j = static_cast<int>(u01(rng) * 7) % 7;
          const double d = uni(0.05 * kDeg, m5);
          p.q(j) = u01(rng) < 0.5 ? m.q_min[j] + d : m.q_max[j] - d;
          if (k == 0) p.near_joint = j;
        }
        break;
      }
      default: break;
    }
    const double az = uni(-kPi, kPi);
    p.tilt_dir_probe = Eigen::Vector3d(std::cos(az), std::sin(az), 0.0);
    if (arm.forward(p.q).translation().z() > s.min_tip_height) return p;
  }
  return p;
}

struct RunResult {
  int index = 0;
  std::uint64_t seed = 0;
  StartPose start{};
  ArmReport arm{};
  double sigma_min0 = 0;            ///< KDL tip Jacobian at the start [m/rad]
  double max_force = 0;             ///< true force, max over the run [N]
  long max_force_step = -1;
  double final_force = 0;           ///< [N]
  double settle_time = 0;           ///< last time the angle error was > settle_tol [s] (0: never)
  double final_angle = 0;           ///< [rad]
  double angle_before_end = 0;      ///< the angle 0.25 s before the end [rad]
  double contact_time = -1;         ///< first time the true force was > 0 [s]
  double scanning_time = -1;        ///< first control frame in kScanning [s]
  bool hit_joint_limit = false;     ///< a kJointLimit status (shaper or controller)
  bool hit_near_singular = false;   ///< a kNearSingular status (shaper or controller)
  double joint_limit_time = -1;     ///< first kJointLimit [s]
  long braking_frames = 0;          ///< control frames with flags.joint_braking
  long braking_steps = 0;           ///< 1 ms shaper steps whose guard reported joint_braking
  double braking_time = -1;         ///< first of either [s]
  bool output_nonfinite = false;    ///< a controller or shaper output was not finite
  bool configured = true;           ///< ProbeController::configure accepted the settings
  long control_frames = 0;
  int first_reflex_kind = -1;       ///< earliest reflex of the run
  long first_reflex_step = -1;
  Reach reach{};                    ///< the task on an ideal arm (computed for unsettled runs only)
  /// The landed pose (axis on the normal, at the holding depth) is reachable from the start
  /// 0.06 rad inside every joint range (KDL, safety/reachability.hpp): the starts the settling
  /// goal counts.
  bool aligned_reachable = false;
  /// Largest tip speed into the skin (along its normal) beyond the controller's own [m/s]:
  /// what the 1 kHz stream and the arm add to the command (0 when they add nothing).
  double max_overshoot_speed = 0;
  double max_overshoot_time = -1;   ///< [s]
  asee::Status final_status = asee::Status::kOk;         ///< the controller's last, else the shaper's
  asee::Status final_shaper_status = asee::Status::kOk;  ///< the shaper's, last step

  bool settled(const SweepSettings& s) const { return settle_time <= s.duration - s.settle_hold; }
  /// Still closing on the normal at the end: the angle halved over the last 0.25 s (kOk says
  /// the truth then: the law is turning the probe onto the normal, the run only ends first).
  bool converging() const { return final_angle < 0.5 * angle_before_end; }
};

/// The controller's settings for the rig: the arm's model (its guard bounds the command with the
/// shaper's default guard settings), the A-SEE 2.0 probe mount, and the landing threshold at the
/// tip's depth in camera 1 (as pipeline.hpp takes it from the rig).
inline asee::ProbeControllerSettings<double> controller_settings(const asee::RobotModel& m) {
  asee::ProbeControllerSettings<double> c;
  c.robot = m;
  c.joint_guard = asee::JointShaperSettings{}.guard;
  c.flange_T_probe = asee::asee2::flange_T_probe<double>();
  c.force.d_threshold = asee::asee2::cam1_T_probe<double>().translation().z();
  return c;
}

/// The skin of a start: its normal s.tilt off the probe axis at the start tip pose T0, leaning
/// toward the start's tilt_dir_probe, the plane s.clearance beyond the tip along it [m].
inline SkinPlane skin_under(const Eigen::Isometry3d& T0, const StartPose& start, const SweepSettings& s,
                            double stiffness) {
  const Eigen::Vector3d z0 = T0.linear().col(2);
  const Eigen::Vector3d lean = T0.linear() * start.tilt_dir_probe;  // unit, perpendicular to z0
  SkinPlane skin;
  skin.normal_in = (std::cos(s.tilt) * z0 + std::sin(s.tilt) * lean).normalized();
  skin.point = T0.translation() + s.clearance * skin.normal_in;
  skin.stiffness = stiffness;
  return skin;
}

/// Run i's task on the ideal arm (safety/reachability.hpp): the landing to the holding depth,
/// then the scenario's slide and twist at the controller's joystick scaling.
inline Reach reach_task(const asee::RobotModel& m, const Vector7& q0, const Eigen::Isometry3d& T0, const SkinPlane& skin,
                        const SweepSettings& s) {
  const asee::ProbeControllerSettings<double> c = controller_settings(m);
  asee::JoystickAxes<double> slide, twist;
  slide.x = s.joy_x;
  slide.y = s.joy_y;
  twist.twist = s.joy_twist;
  Eigen::Vector3d vs, vt;
  asee::joystick_to_velocity(slide, c.teleop, vs);
  asee::joystick_to_velocity(twist, c.teleop, vt);
  const double press = s.clearance + c.force.force_ref / s.stiffness;
  const auto poses = task_poses(T0, skin.normal_in, press, vs.head<2>() * (s.twist_begin - s.slide_begin),
                                vt.z() * (s.rest_begin - s.twist_begin));
  KdlArm ideal(asee::asee2::flange_T_probe<double>());
  const std::vector<double> durations = {s.slide_begin, s.twist_begin - s.slide_begin, s.rest_begin - s.twist_begin};
  return reach_path(ideal, m, q0, poses, durations, c.joint_guard.limit_margin, c.joint_guard.singular_threshold);
}

/// One run. `trace`, if given, gets one CSV line per 1 ms step (see the header line).
inline RunResult run_one(const asee::RobotModel& m, CommandKind path, int i, const SweepSettings& s,
                         std::FILE* trace = nullptr) {
  RunResult r;
  r.index = i;
  r.seed = run_seed(m.name, i);
  const Eigen::Isometry3d flange_T_probe = asee::asee2::flange_T_probe<double>();
  const Eigen::Isometry3d probe_T_cam1 = asee::asee2::cam1_T_probe<double>().inverse();
  {
    KdlArm sampler(flange_T_probe);
    r.start = sample_start(m, i, s, sampler);
  }
  ArmModel arm(m, path, flange_T_probe, r.start.q);
  r.sigma_min0 = sigma_min(arm.kdl().jacobian(r.start.q));

  const Eigen::Isometry3d T0 = arm.base_T_tip();
  const SkinPlane skin = skin_under(T0, r.start, s, s.stiffness);

  std::mt19937_64 noise(r.seed ^ 0xA5A5A5A5ULL);
  std::normal_distribution<double> nn(0.0, s.normal_noise), fn(0.0, s.force_noise);

  asee::JointShaperSettings shs;
  asee::ProbeController<double> ctrl;
  asee::ProbeControllerSettings<double> cs = controller_settings(m);
  cs.path = path == CommandKind::kCartesian ? asee::CommandPath::kCartesianVelocity : asee::CommandPath::kJointVelocity;
  r.configured = ctrl.configure(cs) == asee::Status::kOk;
  shs.guard = cs.joint_guard;
  asee::JointSpaceShaper<double> shaper(cs, shs);
  asee::JointShaperOutput sout;
  asee::ControlInput<double> in;
  asee::ControlOutput<double> out;

  const long steps = std::lround(s.duration / ArmModel::kT);
  const double period = 1.0 / s.control_rate;
  double next_control = 0, last_control = -period;
  Eigen::Isometry3d T = T0;
  asee::Status last_st = asee::Status::kOk;
  if (trace)
    std::fprintf(trace,
                 "t,stage,ctrl_status,shaper_status,force_true,force_z,near_dz,angle_deg,ctrl_vz_tip,guard_scale,"
                 "sigma_guard,cmd_v_norm,cmd_w_norm,tip_vn,q1,q2,q3,q4,q5,q6,q7,qd1,qd2,qd3,qd4,qd5,qd6,qd7,"
                 "ctrl_braking,shaper_braking\n");
  for (long k = 0; k < steps; ++k) {
    const double t = k * ArmModel::kT;
    if (t + 1e-9 >= next_control) {  // 30 Hz control frame
      next_control += period;
      const Eigen::Vector3d z = T.linear().col(2);
      in.normal_probe = T.linear().transpose() * skin.normal_in + Eigen::Vector3d(nn(noise), nn(noise), nn(noise));
      in.normal_valid = true;
      in.normal_time = t;
      in.force_z = skin.force(T.translation()) * z.dot(skin.normal_in) + fn(noise);
      in.force_time = t;
      const Eigen::Isometry3d cam1 = T * probe_T_cam1;
      in.near_dz = skin.depth_along(cam1.translation(), cam1.linear().col(2));
      in.joystick = asee::JoystickAxes<double>{};
      if (t >= s.slide_begin && t < s.twist_begin) {
        in.joystick.x = s.joy_x;
        in.joystick.y = s.joy_y;
      } else if (t >= s.twist_begin && t < s.rest_begin) {
        in.joystick.twist = s.joy_twist;
      }
      in.now = t;
      in.dt = t - last_control;
      last_control = t;
      in.q = arm.q();
      const asee::Status st = ctrl.update(in, out);
      last_st = st;
      ++r.control_frames;
      if (st == asee::Status::kJointLimit && !r.hit_joint_limit) {
        r.hit_joint_limit = true;
        r.joint_limit_time = t;
      }
      if (st == asee::Status::kNearSingular || out.flags.near_singular) r.hit_near_singular = true;
      if (out.flags.joint_braking) {
        if (r.braking_time < 0) r.braking_time = t;
        ++r.braking_frames;
      }
      if (!(out.tip_twist_base.allFinite() && out.qdot.allFinite())) r.output_nonfinite = true;
      if (out.stage == asee::ContactStage::kScanning && r.scanning_time < 0) r.scanning_time = t;
      shaper.set_target_tip_twist(out.tip_twist_base);
    }
    const asee::Status sst = shaper.step(arm.q(), sout);
    if (sst == asee::Status::kJointLimit && !r.hit_joint_limit) {
      r.hit_joint_limit = true;
      r.joint_limit_time = t;
    }
    if (sst == asee::Status::kNearSingular) r.hit_near_singular = true;
    if (sout.guard.joint_braking) {
      if (r.braking_time < 0) r.braking_time = t;
      ++r.braking_steps;
    }
    if (!(sout.tip_twist_base.allFinite() && sout.qdot.allFinite())) r.output_nonfinite = true;
    arm.step(sout.tip_twist_base, sout.qdot);

    T = arm.base_T_tip();
    const double f = skin.force(T.translation());
    if (f > r.max_force) {
      r.max_force = f;
      r.max_force_step = k;
    }
    if (f > 0 && r.contact_time < 0) r.contact_time = t + ArmModel::kT;
    const double c = std::max(-1.0, std::min(1.0, T.linear().col(2).dot(skin.normal_in)));
    const double err = std::acos(c);
    if (err > s.settle_tol) r.settle_time = t + ArmModel::kT;
    r.final_angle = err;
    if (k == steps - 1 - std::lround(0.25 / ArmModel::kT)) r.angle_before_end = err;
    r.final_force = f;
    {  // the tip's speed into the skin beyond what the controller asked
      const double vn = (arm.kdl().jacobian(arm.q()) * arm.qdot()).head<3>().dot(skin.normal_in);
      const double asked = std::max(0.0, out.tip_twist_base.head<3>().dot(skin.normal_in));
      if (vn - asked > r.max_overshoot_speed) {
        r.max_overshoot_speed = vn - asked;
        r.max_overshoot_time = t;
      }
    }
    if (trace) {
      const Vector7& q = arm.q();
      const Vector7& qd = arm.qdot();
      const Eigen::Vector3d vz = out.tip_twist_base.head<3>();
      std::fprintf(trace, "%.3f,%d,%s,%s,%.4f,%.4f,%.5f,%.3f,%.5f,%.4f,%.5f,%.5f,%.5f,%.5f", t + ArmModel::kT,
                   static_cast<int>(out.stage), asee::to_string(last_st), asee::to_string(sst), f, in.force_z, in.near_dz,
                   err / kDeg, vz.dot(T.linear().col(2)), sout.guard.scale, sout.guard.sigma_min,
                   sout.tip_twist_base.head<3>().norm(), sout.tip_twist_base.tail<3>().norm(),
                   (arm.kdl().jacobian(q) * qd).head<3>().dot(skin.normal_in));
      for (int j = 0; j < 7; ++j) std::fprintf(trace, ",%.5f", q(j));
      for (int j = 0; j < 7; ++j) std::fprintf(trace, ",%.5f", qd(j));
      std::fprintf(trace, ",%d,%d\n", out.flags.joint_braking ? 1 : 0, sout.guard.joint_braking ? 1 : 0);
    }
  }
  r.arm = arm.report();
  r.final_status = last_st != asee::Status::kOk ? last_st : sout.status;  // what the stream says
  r.final_shaper_status = sout.status;
  if (!r.settled(s)) r.reach = reach_task(m, r.start.q, T0, skin, s);
  {
    const asee::ProbeControllerSettings<double> c = controller_settings(m);
    const double press = s.clearance + c.force.force_ref / s.stiffness;
    const Eigen::Isometry3d landed = task_poses(T0, skin.normal_in, press, Eigen::Vector2d::Zero(), 0.0).front();
    r.aligned_reachable = pose_reachable(m, flange_T_probe, r.start.q, landed, kAlignedMargin);
  }
  for (int kind = 0; kind < kReflexKinds; ++kind) {
    const long st = r.arm.first[kind].step;
    if (r.arm.count[kind] > 0 && (r.first_reflex_step < 0 || st < r.first_reflex_step)) {
      r.first_reflex_step = st;
      r.first_reflex_kind = kind;
    }
  }
  return r;
}

inline std::string format_q(const Vector7& q) {
  char b[160];
  std::snprintf(b, sizeof b, "{%.6f, %.6f, %.6f, %.6f, %.6f, %.6f, %.6f}", q(0), q(1), q(2), q(3), q(4), q(5), q(6));
  return b;
}

}  // namespace asee_test::safety
