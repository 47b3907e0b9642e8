// SPDX-License-Identifier: MIT
// The whole scan through asee::ScanSession on the test-side arm (safety/arm_model.hpp: KDL, the
// robot's own undamped inverse, libfranka's own limitRate), one 1 ms tick at a time:
//   start at t = 0 from 1 cm above the skin, 30 deg off its normal; landing; a joystick slide
//   [3.0, 4.5) s and a twist [4.5, 5.5) s; finish at 6 s; leaving the skin and the return to the
//   start pose; the run ends when the session is home (or at `duration`).
// What is uncertain is drawn at random per run (seeded) from a family, and printed with the run:
//   skin stiffness 0.3-3 N/mm; the cameras: 15-60 Hz, 20-80 ms from capture to the mailbox, the
//   second camera 0-1 frame after the first, 0-10 % of frames lost; the wrench estimate's noise
//   0.02-0.2 N and zero offset 0-0.3 N.
// Faults are injected on top (Fault): a perception outage, stale or frozen joint readings, a
// lost force reading, the body rising into the probe, and a slide held until the travel box.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <deque>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "asee/session/scan_session.hpp"
#include "safety/sweep_scenario.hpp"

namespace asee_test::safety {

enum class Fault : int {
  kNone = 0,
  kOutage,      ///< no perception result for 1.2 s from 3.2 s (during the slide)
  kStaleQ,      ///< the joint stamp stops at 3.5 s (the driver's state is stuck)
  kFrozenQ,     ///< the joints read the same from 3.5 s, their stamp advancing
  kForceLost,   ///< no force reading from 3.5 s
  kBodyRises,   ///< the skin moves 40 mm/s into the probe for 0.5 s from 3.5 s, then back over 1 s
  kTravel,      ///< the slide is held from 3.0 s, no finish: the tip leaves the travel box
  kFaults
};

inline const char* fault_name(Fault f) {
  switch (f) {
    case Fault::kNone: return "workflow";
    case Fault::kOutage: return "outage";
    case Fault::kStaleQ: return "stale_q";
    case Fault::kFrozenQ: return "frozen_q";
    case Fault::kForceLost: return "force_lost";
    case Fault::kBodyRises: return "body_rises";
    case Fault::kTravel: return "travel";
    default: return "?";
  }
}

/// The family member of one run: what the world and the sensors are like.
struct World {
  double stiffness = 1000;      ///< [N/m]
  double frame_rate = 30;       ///< [Hz]
  double latency = 0.04;        ///< capture to mailbox [s]
  double cam2_lag = 0;          ///< second camera after the first [s]
  double drop = 0;              ///< share of frames lost [-]
  double force_noise = 0.05;    ///< [N]
  double force_offset = 0.1;    ///< the wrench estimate's zero [N]
};

inline World draw_world(std::uint64_t seed) {
  std::mt19937_64 g(seed ^ 0xC0FFEEULL);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  World w;
  w.stiffness = 300.0 * std::pow(10.0, u(g));  // 0.3-3 N/mm, log-uniform
  w.frame_rate = 15.0 + 45.0 * u(g);
  w.latency = 0.02 + 0.06 * u(g);
  w.cam2_lag = u(g) / w.frame_rate;
  w.drop = 0.1 * u(g);
  w.force_noise = 0.02 + 0.18 * u(g);
  w.force_offset = 0.3 * u(g);
  return w;
}

inline std::string describe(const World& w) {
  char b[200];
  std::snprintf(b, sizeof b, "k=%.0f N/m, %.0f Hz, latency %.0f ms, cam2 +%.0f ms, drop %.0f%%, noise %.2f N, zero %.2f N",
                w.stiffness, w.frame_rate, w.latency * 1e3, w.cam2_lag * 1e3, w.drop * 100, w.force_noise,
                w.force_offset);
  return b;
}

struct SessionRun {
  int index = 0;
  Fault fault = Fault::kNone;
  World world{};
  StartPose start{};
  ArmReport arm{};
  bool configured = false;
  bool refused = false;            ///< the start was refused (a joint inside its soft band)
  std::string refusal;             ///< its message
  double max_q_move_refused = 0;   ///< joint motion after a refused start [rad]
  double max_force = 0;            ///< true force over the run [N]
  double max_force_after_finish = 0;
  double drag_after_finish = 0;    ///< tip travel along the skin while touching it after finish [m]
  bool home = false;               ///< back home after the finish
  double home_time = -1;           ///< [s]
  double finish_time = -1;
  asee::SessionState final_state = asee::SessionState::kHome;
  asee::FaultCause final_fault = asee::FaultCause::kNone;
  double fault_time = -1;          ///< first tick in kFault [s]
  double scanning_time = -1;       ///< first tick in kScanning [s]
  double off_skin_time = -1;       ///< after the fault: first tick with no contact [s]
  bool output_nonfinite = false;
  double settle_angle = 0;         ///< probe axis to the skin normal at 5.9 s [rad]
  // kOutage
  /// How far the probe turned away from the normal in the outage, up to the fault, after coming
  /// closest to it:
  /// max over t of e(t) - min_{s <= t} e(s), e the axis-to-normal angle [rad] (the skin is a plane).
  double outage_pass = 0;
  double outage_slide = 0;         ///< tip travel along the skin in the outage [m]
  // kFrozenQ: the arm's own joint travel (max over joints of the integral of |q_dot|) from the
  // freeze to the fault [rad]
  double frozen_travel = 0;
  // kTravel: the tip's farthest excursion from its start, max-norm on the base axes [m]
  double max_excursion = 0;
  // The return home: the largest tip-twist target while returning, as a share of the session's
  // own bounds (return_max_speed, return_max_rot) [1]
  double return_speed_share = 0;
  double return_rot_share = 0;
  // kBodyRises
  double cap_reaction = -1;        ///< first reading above the cap to the tip moving out of the body [s]
  double time = 0;                 ///< simulated [s]
};

struct SessionScenario {
  double duration = 20.0;      ///< [s]
  double finish_at = 6.0;      ///< [s]
  SweepSettings sweep{};       ///< start poses, tilt, clearance, joystick schedule
};

inline SessionRun run_session(const asee::RobotModel& m, CommandKind path, int i, Fault fault,
                              const SessionScenario& sc = {}, const asee::SessionSettings* override_settings = nullptr,
                              std::FILE* trace = nullptr,
                              const asee::ProbeControllerSettings<double>* override_controller = nullptr) {
  using asee::SessionState;
  SessionRun r;
  r.index = i;
  r.fault = fault;
  const std::uint64_t seed = run_seed(m.name, i);
  r.world = draw_world(seed);
  const World& w = r.world;
  const SweepSettings& s = sc.sweep;
  const Eigen::Isometry3d flange_T_probe = asee::asee2::flange_T_probe<double>();
  const Eigen::Isometry3d probe_T_cam1 = asee::asee2::cam1_T_probe<double>().inverse();
  {
    KdlArm sampler(flange_T_probe);
    r.start = sample_start(m, i, s, sampler);
  }
  ArmModel arm(m, path, flange_T_probe, r.start.q);
  const Eigen::Isometry3d T0 = arm.base_T_tip();
  SkinPlane skin = skin_under(T0, r.start, s, w.stiffness);  // moves in the body-rises fault

  static asee::ScanSession session;  // 40 kB of history: not on the stack
  asee::SessionSettings ss = override_settings ? *override_settings : asee::SessionSettings{};
  ss.path = path == CommandKind::kCartesian ? asee::CommandPath::kCartesianVelocity : asee::CommandPath::kJointVelocity;
  r.configured = session.configure(override_controller ? *override_controller : controller_settings(m), ss) ==
                 asee::Status::kOk;
  if (!r.configured) return r;

  std::mt19937_64 noise(seed ^ 0x5E55ULL);
  std::normal_distribution<double> nn(0.0, s.normal_noise), fn(0.0, w.force_noise);
  std::uniform_real_distribution<double> u01(0.0, 1.0);

  struct Pending {
    double due;
    asee::PerceptionSnapshot snap;
  };
  std::deque<Pending> pending;
  std::deque<std::pair<double, Eigen::Isometry3d>> poses;  // the true tip pose, for capture times
  const auto pose_at = [&](double t) {
    for (auto it = poses.rbegin(); it != poses.rend(); ++it)
      if (it->first <= t + 1e-9) return it->second;
    return poses.front().second;
  };
  double next_capture = 0.0;
  std::uint64_t frame = 0;
  asee::SessionInput in;
  asee::SessionOutput out;
  Vector7 q_reported = arm.q();
  double q_stamp = 0;
  bool finished = false;
  Eigen::Vector3d p_outage = T0.translation();
  double outage_min_error = 10.0;
  Eigen::Vector3d p_finish_contact = Eigen::Vector3d::Constant(std::nan(""));
  double first_cap_reading = -1;
  const double cap = session.controller().settings().safety.force_cap;
  const long steps = std::lround(sc.duration / ArmModel::kT);
  const bool hold_slide = fault == Fault::kTravel;
  for (long k = 0; k < steps; ++k) {
    const double t = k * ArmModel::kT;
    if (fault == Fault::kBodyRises && t >= 3.5 && t < 4.0) skin.point -= 0.04 * ArmModel::kT * skin.normal_in;
    if (fault == Fault::kBodyRises && t >= 4.0 && t < 5.0) skin.point += 0.02 * ArmModel::kT * skin.normal_in;
    const Eigen::Isometry3d T = arm.base_T_tip();
    poses.emplace_back(t, T);
    if (poses.size() > 400) poses.pop_front();

    // --- the cameras: capture, latency, loss ----------------------------------------------
    if (t + 1e-9 >= next_capture) {
      next_capture += 1.0 / w.frame_rate;
      const double t2 = t + w.cam2_lag;  // the second camera's frame comes later
      if (u01(noise) >= w.drop) {
        asee::PerceptionSnapshot p;
        p.cam1_stamp = t;
        p.cam2_stamp = t2;
        p.frame = ++frame;
        p.result.counts.cam1_in = p.result.counts.cam2_in = 1000;
        Pending pe{t2 + w.latency, p};
        pending.push_back(pe);
      }
    }
    while (!pending.empty() && pending.front().due <= t + 1e-9) {
      asee::PerceptionSnapshot p = pending.front().snap;
      pending.pop_front();
      const bool out_now = fault == Fault::kOutage && t >= 3.2 && t < 4.4;
      if (out_now) continue;
      // The fused normal: the two cameras' views, each in the probe frame of its capture.
      const Eigen::Isometry3d T1 = pose_at(p.cam1_stamp), T2 = pose_at(p.cam2_stamp);
      Eigen::Vector3d n = (T1.linear().transpose() * skin.normal_in + T2.linear().transpose() * skin.normal_in).normalized();
      n += Eigen::Vector3d(nn(noise), nn(noise), nn(noise));
      p.result.estimate.status = n.z() > 0 ? asee::Status::kOk : asee::Status::kDegenerate;
      p.result.estimate.normal_probe = n.normalized().cast<float>();
      const Eigen::Isometry3d cam1 = T1 * probe_T_cam1;
      p.result.near_dz = float(skin.depth_along(cam1.translation(), cam1.linear().col(2)));
      session.mailbox().publish(p);
    }

    // --- the robot's state as the driver reads it ------------------------------------------
    const bool q_stuck = (fault == Fault::kStaleQ || fault == Fault::kFrozenQ) && t >= 3.5;
    if (!q_stuck) q_reported = arm.q();
    if (!(fault == Fault::kStaleQ && t >= 3.5)) q_stamp = t;
    in.q = q_reported;
    in.q_stamp = q_stamp;
    const double f_true = skin.force(T.translation());
    const bool force_gone = fault == Fault::kForceLost && t >= 3.5;
    in.force_z = force_gone ? std::nan("") : f_true * T.linear().col(2).dot(skin.normal_in) + w.force_offset + fn(noise);
    in.force_stamp = force_gone ? 3.5 : t;
    in.now = t;
    in.joystick = asee::JoystickAxes<double>{};
    if ((t >= s.slide_begin && t < s.twist_begin) || (hold_slide && t >= s.slide_begin)) {
      in.joystick.x = s.joy_x;
      in.joystick.y = s.joy_y;
    } else if (t >= s.twist_begin && t < s.rest_begin) {
      in.joystick.twist = s.joy_twist;
    }
    in.request = asee::SessionRequest{};
    in.request.start = k == 0;
    if (!hold_slide && !finished && t >= sc.finish_at) {
      in.request.finish = true;
      finished = true;
      r.finish_time = t;
    }

    session.tick(in, out);
    if (k == 0 && out.flags.start_refused) {
      r.refused = true;
      r.refusal = session.refusal();
    }
    if (!(out.qdot.allFinite() && out.tip_twist_base.allFinite())) r.output_nonfinite = true;
    arm.step(out.tip_twist_base, out.qdot);

    // --- what happened, measured on the arm and the skin -------------------------------------
    const Eigen::Isometry3d Tn = arm.base_T_tip();
    const Eigen::Vector3d p = Tn.translation(), z = Tn.linear().col(2);
    const double f = skin.force(p);
    r.max_force = std::max(r.max_force, f);
    if (r.refused) r.max_q_move_refused = std::max(r.max_q_move_refused, (arm.q() - r.start.q).cwiseAbs().maxCoeff());
    if (std::fabs(t - 5.9) < 0.5 * ArmModel::kT) r.settle_angle = std::acos(std::clamp(z.dot(skin.normal_in), -1.0, 1.0));
    if (finished) {
      r.max_force_after_finish = std::max(r.max_force_after_finish, f);
      if (f > 0) {
        if (!std::isfinite(p_finish_contact.x())) p_finish_contact = p;
        const Eigen::Vector3d d = p - p_finish_contact;
        r.drag_after_finish = std::max(r.drag_after_finish, (d - d.dot(skin.normal_in) * skin.normal_in).norm());
      }
      if (r.home_time < 0 && out.state == SessionState::kHome && t > r.finish_time) {
        r.home = true;
        r.home_time = t;
      }
    }
    r.max_excursion = std::max(r.max_excursion, (p - T0.translation()).cwiseAbs().maxCoeff());
    if (out.state == SessionState::kReturning) {
      const auto& V = session.shaper().target_tip_twist();
      r.return_speed_share = std::max(r.return_speed_share, V.head<3>().norm() / ss.return_max_speed);
      r.return_rot_share = std::max(r.return_rot_share, V.tail<3>().norm() / ss.return_max_rot);
    }
    if (fault == Fault::kFrozenQ && t >= 3.5 && r.fault_time < 0 && out.state != SessionState::kFault)
      r.frozen_travel += arm.qdot().cwiseAbs().maxCoeff() * ArmModel::kT;
    if (out.state == SessionState::kFault && r.fault_time < 0) r.fault_time = t;
    if (out.state == SessionState::kScanning && r.scanning_time < 0) r.scanning_time = t;
    if (r.fault_time >= 0 && r.off_skin_time < 0 && f <= 0) r.off_skin_time = t;
    if (fault == Fault::kOutage) {
      if (std::fabs(t - 3.2) < 0.5 * ArmModel::kT) p_outage = p;
      if (t >= 3.2 && t < 4.4) {
        // The turn in the hold, up to the fault: the fault's retraction may turn the probe about
        // its tip to free a joint at its soft limit (Panda Cartesian run 26: 3.0 deg), which
        // moves no tip; the slide counts to the end of the outage.
        if (r.fault_time < 0) {
          const double e = std::acos(std::clamp(z.dot(skin.normal_in), -1.0, 1.0));
          outage_min_error = std::min(outage_min_error, e);
          r.outage_pass = std::max(r.outage_pass, e - outage_min_error);
        }
        const Eigen::Vector3d d = p - p_outage;
        r.outage_slide = std::max(r.outage_slide, (d - d.dot(skin.normal_in) * skin.normal_in).norm());
      }
    }
    if (fault == Fault::kBodyRises && first_cap_reading < 0 && out.force_normal > cap) first_cap_reading = t;
    if (first_cap_reading >= 0 && r.cap_reaction < 0) {
      const Vector6 V = arm.kdl().jacobian(arm.q()) * arm.qdot();
      const double skin_speed = t < 4.0 ? 0.04 : 0.0;  // the body's own motion along -normal_in
      if (V.head<3>().dot(skin.normal_in) + skin_speed < 0) r.cap_reaction = t + ArmModel::kT - first_cap_reading;
    }
    if (trace) {
      std::fprintf(trace, "%.3f,%s,%s,%s,%.4f,%.4f,%.3f,%.5f,%.5f,%.5f,%d,%d,%d,%.4f,%.5f,%.5f", t,
                   asee::to_string(out.state), asee::to_string(out.fault), asee::to_string(out.status), f,
                   out.force_normal, std::acos(std::clamp(z.dot(skin.normal_in), -1.0, 1.0)) / kDeg, p.x(), p.y(),
                   p.z(), out.flags.new_frame ? 1 : 0, out.flags.frame_rejected ? 1 : 0, out.flags.control_step ? 1 : 0,
                   out.guard.scale, out.guard.sigma_min, session.last_control().twist_body(2));
      for (int j = 0; j < 7; ++j) std::fprintf(trace, ",%.4f", arm.q()(j));
      std::fprintf(trace, "\n");
    }
    r.time = t + ArmModel::kT;
    if (r.refused && t > 0.5) break;
    if (r.home && t > r.home_time + 0.2) break;
    if (r.fault_time >= 0 && out.state == SessionState::kFault && session.shaper().velocity().isZero(0.0) &&
        t > r.fault_time + 0.2)
      break;
  }
  r.arm = arm.report();
  r.final_state = out.state;
  r.final_fault = out.fault;
  return r;
}

inline std::string describe(const SessionRun& r) {
  std::string reflex;
  for (int k = 0; k < kReflexKinds; ++k)
    if (r.arm.count[k] > 0) {
      char e[160];
      std::snprintf(e, sizeof e, " [%s x%ld first at %.3f s, index %d, %.4g against %.4g]", reflex_name(k),
                    r.arm.count[k], r.arm.first[k].step * ArmModel::kT, r.arm.first[k].index, r.arm.first[k].value,
                    r.arm.first[k].limit);
      reflex += e;
    }
  char b[600];
  std::snprintf(b, sizeof b,
                "run %d %s [%s] %s: reflexes %ld%s, max F %.2f N (after finish %.2f), drag %.2f mm, home %s at %.2f s, "
                "final %s/%s, fault at %.3f s, off skin at %.3f s, angle at 5.9 s %.2f deg, outage pass %.2f deg "
                "slide %.1f mm, cap reaction %.1f ms%s%s",
                r.index, fault_name(r.fault), describe(r.world).c_str(), family_name(r.start.family), r.arm.reflexes(),
                reflex.c_str(), r.max_force, r.max_force_after_finish, r.drag_after_finish * 1e3, r.home ? "yes" : "no", r.home_time,
                asee::to_string(r.final_state), asee::to_string(r.final_fault), r.fault_time, r.off_skin_time,
                r.settle_angle / kDeg, r.outage_pass / kDeg, r.outage_slide * 1e3, r.cap_reaction * 1e3,
                r.refused ? ", refused: " : "", r.refused ? r.refusal.c_str() : "");
  return b;
}

}  // namespace asee_test::safety
