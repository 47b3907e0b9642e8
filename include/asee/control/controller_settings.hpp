// SPDX-License-Identifier: MIT
// ProbeController's settings, each described once (core/setting.hpp): visit_controller_settings
// hands every setting's description and field to a visitor; the ROS control node's parameters,
// the tools' flags, docs/settings.md and validate() below are made from it. Defaults are the
// fields' own initializers. Not in the table: the arm (`robot`, a RobotModel), the command
// `path`, the rig's flange_T_probe, and d~ (force.d_threshold), which Pipeline::set_rig takes from cam1_T_probe.
#pragma once

#include "asee/control/command_path.hpp"
#include "asee/control/force_law.hpp"
#include "asee/control/force_tare.hpp"
#include "asee/control/joint_guard.hpp"
#include "asee/control/moving_average.hpp"
#include "asee/control/orientation_law.hpp"
#include "asee/control/safety.hpp"
#include "asee/control/teleop.hpp"
#include "asee/core/setting.hpp"
#include "asee/robot/robot_model.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <string>

namespace asee {

/// Settings of ProbeController; each member documents its own defaults.
template <class Scalar>
struct ProbeControllerSettings {
  MovingAverageSettings moving_average{};
  OrientationLawSettings orientation{};
  ForceLawSettings force{};
  /// The force sensor's zero, taken while the probe is in the air during landing.
  ForceTareSettings force_tare{};
  TeleopSettings teleop{};
  SafetySettings safety{};
  /// The arm, set once for the whole stack: its kinematics give the Jacobian of eq. (5), its
  /// joint and Cartesian limits bound every command; the 1 kHz shaper takes it from here
  /// (JointSpaceShaper::configure). Panda by default; fr3_model(), iiwa14_model() or your own.
  RobotModel robot = panda_model();
  /// How the joint-space consequence of the twist is bounded (eq. (5) undamped, as the robot).
  JointGuardSettings joint_guard{};
  /// The interface the command feeds; the twist outputs carry its guard's factors. On the
  /// Cartesian path the robot inverts the twist itself (no null space to lean on); on the
  /// joint path the guard may hold a joint at its bound and let the other six carry the task.
  /// ScanSession sets it from its own settings.
  CommandPath path = CommandPath::kCartesianVelocity;
  /// Joystick slide/twist only in the scanning stage (paper Sec. II-E: "once contact is
  /// established, the operator gains control").
  bool teleop_only_when_scanning = true;
  /// The tool: probe tip pose in the flange frame; identity by default (set the calibrated
  /// mount). The shaper takes it from here too.
  Eigen::Transform<Scalar, 3, Eigen::Isometry> flange_T_probe = Eigen::Transform<Scalar, 3, Eigen::Isometry>::Identity();
};

/// Calls f(const SettingInfo&, field&) for every described setting of `s` (const to read only).
template <class S, class F>
void visit_controller_settings(S& s, F&& f) {
  const Range unit_open_right{0, 1, false, true};  // [0, 1)
  f(SettingInfo{"moving_average/window", "window", "samples", "moving average of the normal (paper, Sec. II-C)",
                Range::closed(1, 64)},
    s.moving_average.window);
  f(SettingInfo{"orientation/kp", "kp", "1/s", "K_p of eq. (2); this library's choice, tuned in expt. A1",
                Range::closed(0, 100)},
    s.orientation.kp);
  f(SettingInfo{"orientation/kd", "kd", "1", "K_d of eq. (2); this library's choice", Range::closed(0, 10)},
    s.orientation.kd);
  f(SettingInfo{"orientation/max_rate", "max-rate", "rad/s", "bound on the norm of (omega_x, omega_y)",
                Range::above(0, 10)},
    s.orientation.max_rate);
  f(SettingInfo{"orientation/sigma_slow", "sigma-slow", "rad",
                "the tilt slows above this uncertainty of the normal (1 sigma)", Range::closed(0, 0.5)},
    s.orientation.sigma_slow);
  f(SettingInfo{"orientation/sigma_hold", "sigma-hold", "rad",
                "the tilt holds at or above this uncertainty of the normal (flag uncertain)", Range::above(0, 0.5)},
    s.orientation.sigma_hold);
  f(SettingInfo{"force/force_ref", "force-ref", "N", "F~ of eq. (4) (paper, Sec. III-C); at most half the cap",
                Range::above(0, 12.5)},
    s.force.force_ref);
  f(SettingInfo{"force/kp_landing", "kp-landing", "1/s", "K_p1 of eq. (4), landing; this library's choice",
                Range::closed(0, 100)},
    s.force.kp_landing);
  f(SettingInfo{"force/kp_scanning", "kp-scanning", "m/(N s)",
                "K_p2 of eq. (4), scanning; stable for skin up to 5 N/mm at 30 Hz", Range::closed(0, 0.01)},
    s.force.kp_scanning);
  // kp_scanning at most 0.01 m/(N s) (6.7x the default) and w at least 0.1: at 1 m/(N s), or w =
  // 0.001 (a 1000-frame lag, an undamped loop), the session's combined sweep pressed 26-32 N
  // against a 25 N cap.
  f(SettingInfo{"force/smoothing", "smoothing", "1", "w of eq. (3); this library's choice",
                Range{0.1, 1.0, false, true}},
    s.force.smoothing);
  f(SettingInfo{"force/stage_hysteresis", "stage-hysteresis", "m",
                "scanning returns to landing at min(d_z) >= d~ + this", Range::closed(0, 1)},
    s.force.stage_hysteresis);
  // At least 0.5 N: below it a force sensor's noise and zero offset read as contact in the air,
  // and a retraction waiting for "off the skin" never ends (the session's combined sweep, at 0).
  f(SettingInfo{"force/contact_force", "contact-force", "N", "a force that also ends landing (after Sec. II-E)",
                Range::closed(0.5, 25)},
    s.force.contact_force);
  f(SettingInfo{"force/max_speed", "force-max-speed", "m/s", "bound on |v| of eq. (4) before smoothing",
                Range::above(0, 0.1)},
    s.force.max_speed);
  f(SettingInfo{"force_tare/enabled", "tare", "", "take the force sensor's zero in the air during landing"},
    s.force_tare.enabled);
  f(SettingInfo{"force_tare/min_samples", "tare-min-samples", "samples", "in-air readings before the tare is used",
                Range::closed(1, static_cast<double>(ForceTare<double>::kCapacity))},
    s.force_tare.min_samples);
  f(SettingInfo{"force_tare/max_offset", "tare-max-offset", "N", "a larger median is not a zero offset: no tare",
                Range::closed(0, 50)},
    s.force_tare.max_offset);
  f(SettingInfo{"teleop/dead_zone", "dead-zone", "1", "joystick dead zone on each axis", unit_open_right},
    s.teleop.dead_zone);
  f(SettingInfo{"teleop/max_slide_speed", "max-slide-speed", "m/s", "slide speed at full deflection",
                Range::closed(0, 1)},
    s.teleop.max_slide_speed);
  f(SettingInfo{"teleop/max_twist_rate", "max-twist-rate", "rad/s", "twist rate at full deflection",
                Range::closed(0, 10)},
    s.teleop.max_twist_rate);
  f(SettingInfo{"teleop_only_when_scanning", "teleop-only-when-scanning", "",
                "joystick only once in contact (paper, Sec. II-E)"},
    s.teleop_only_when_scanning);
  // At most 25 N: what may press on a patient (2.5x the default cap, 7x the paper's F~). The
  // session's sweep runs both ends of the cap, F~ and the contact force.
  f(SettingInfo{"safety/force_cap", "force-cap", "N", "above it F_z / cos(tilt) retracts the probe (about 3x F~)",
                Range::above(0, 25)},
    s.safety.force_cap);
  f(SettingInfo{"safety/retract_speed", "retract-speed", "m/s", "retraction along -z above the cap",
                Range::above(0, 1)},
    s.safety.retract_speed);
  f(SettingInfo{"safety/max_linear_speed", "max-linear-speed", "m/s", "bound on the body twist's linear norm",
                Range::above(0, 10)},
    s.safety.max_linear_speed);
  f(SettingInfo{"safety/max_angular_speed", "max-angular-speed", "rad/s", "bound on the body twist's angular norm",
                Range::above(0, 10)},
    s.safety.max_angular_speed);
  f(SettingInfo{"safety/normal_timeout", "normal-timeout", "s", "no valid normal this long: omega_x = omega_y = 0",
                Range::above(0, 60)},
    s.safety.normal_timeout);
  f(SettingInfo{"safety/force_timeout", "force-timeout", "s", "an older force reading stops z motion",
                Range::above(0, 60)},
    s.safety.force_timeout);
  f(SettingInfo{"joint_guard/velocity_fraction", "velocity-fraction", "1",
                "share of each joint's velocity bound a command may use", Range::above(0, 1)},
    s.joint_guard.velocity_fraction);
  // The ends below are where the session sweep (tests/safety/session_sweep.cpp, GainEnds)
  // gives 0 reflexes on both arms and paths: a margin of 0 gave reflexes on both arms (0.02
  // none), braking at 1.5 or 50 rad/s^2 on the FR3's joint path (0.6 none), and a threshold of
  // 0.002 m/rad on the FR3 (0.02 none).
  f(SettingInfo{"joint_guard/limit_margin", "limit-margin", "rad",
                "soft limit inside each joint limit (wider than the FR3's zero-velocity bands)", Range::closed(0.02, 0.5)},
    s.joint_guard.limit_margin);
  f(SettingInfo{"joint_guard/brake_acc", "brake-acc", "rad/s^2", "braking toward a soft limit", Range::above(0, 0.6)},
    s.joint_guard.brake_acc);
  f(SettingInfo{"joint_guard/singular_threshold", "singular-threshold", "m/rad",
                "sigma_min below which the twist slows and kNearSingular is reported", Range::closed(0.02, 1)},
    s.joint_guard.singular_threshold);
  f(SettingInfo{"joint_guard/singular_stop", "singular-stop", "m/rad", "sigma_min at or below which the command stops",
                Range::closed(0, 1)},
    s.joint_guard.singular_stop);
  f(SettingInfo{"joint_guard/nullspace_gain", "nullspace-gain", "rad/s",
                "joint centering in the null space, per unit of normalised distance from mid-range (joint path)",
                Range::closed(0, 1)},
    s.joint_guard.nullspace_gain);
  // The null space's ends at most 1 rad/s: at 2-10 rad/s with limit_margin at 0.02 rad the
  // session's combined sweep drove a joint into its limit on the joint path (both arms).
  f(SettingInfo{"joint_guard/nullspace_max", "nullspace-max", "rad/s", "bound on each joint's null-space velocity",
                Range::closed(0, 1)},
    s.joint_guard.nullspace_max);
}

/// Every described setting inside its range, then the rules between fields; "" when all hold,
/// else one line naming the first that does not. Builds a string only on failure.
template <class Scalar>
std::string validate(const ProbeControllerSettings<Scalar>& s) {
  if (std::string why = first_out_of_range([&s](auto&& f) { visit_controller_settings(s, f); }); !why.empty())
    return why;
  const SafetySettings& sf = s.safety;
  const ForceLawSettings& f = s.force;
  // The hold needs room below the cap for the force's noise, the skin's give and the landing's
  // overshoot (sweeps at the defaults: up to 4 N for F~ = 3.5 N).
  if (!(s.orientation.sigma_slow < s.orientation.sigma_hold))
    return "orientation/sigma_slow must be below orientation/sigma_hold";
  if (!(f.force_ref <= 0.5 * sf.force_cap)) return "force/force_ref must be below safety/force_cap, at most half of it";
  // Landing presses until contact_force where the depth never says contact (a tilted skin): at
  // 10 N against the 10 N cap the session sweep saw 10.5 N.
  if (!(f.contact_force <= 0.5 * sf.force_cap))
    return "force/contact_force must be below safety/force_cap, at most half of it";
  if (!(std::isfinite(f.d_threshold) && f.d_threshold > 0.0)) return "force.d_threshold (the rig's d~) must be > 0 [m]";
  if (!(s.force_tare.max_offset < f.force_ref)) return "force_tare/max_offset must be below force/force_ref";
  if (!(sf.retract_speed <= sf.max_linear_speed))
    return "safety/retract_speed must not exceed safety/max_linear_speed";
  if (!(sf.max_linear_speed <= s.robot.cartesian.max_lin_vel && sf.max_angular_speed <= s.robot.cartesian.max_rot_vel))
    return "safety speed limits must not exceed the robot's Cartesian velocity limits";
  if (!(s.joint_guard.singular_stop < s.joint_guard.singular_threshold))
    return "joint_guard/singular_stop must be below joint_guard/singular_threshold";
  // The null space's fastest joint brakes to rest within the soft margin at brake_acc:
  // v^2 / (2 a) <= margin. Faster, with a 0.02 rad margin, the session's combined sweep drove a
  // joint into its limit on the joint path (Panda, FR3, iiwa14).
  if (!(s.joint_guard.nullspace_max * s.joint_guard.nullspace_max <=
        2.0 * s.joint_guard.brake_acc * s.joint_guard.limit_margin))
    return "joint_guard/nullspace_max must be at most sqrt(2 x joint_guard/brake_acc x joint_guard/limit_margin)";
  if (!s.flange_T_probe.matrix().allFinite()) return "flange_T_probe must be finite";
  if (std::string why = validate(s.robot); !why.empty()) return why;
  return {};
}

}  // namespace asee
