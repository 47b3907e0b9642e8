// SPDX-License-Identifier: MIT
// ScanSession's settings, each described once (core/setting.hpp) as the controller's are: the
// 1 kHz supervisor's timeouts and tiers, the retraction, the return home and the stream's
// shares. validate_session() refuses what the session cannot run safely, with one line that
// names the setting.
#pragma once

#include "asee/control/controller_settings.hpp"
#include "asee/control/joint_space_shaper.hpp"
#include "asee/core/setting.hpp"

#include <cmath>
#include <string>

namespace asee {

/// Settings of ScanSession. Library choices, each with its reason.
struct SessionSettings {
  /// Which interface the command feeds: the session sets the controller's `path` (and so the
  /// shaper's) from it.
  CommandPath path = CommandPath::kCartesianVelocity;
  /// Joint positions stamped longer ago than this are stale: fault [s] (libfranka: every 1 ms).
  double q_timeout = 0.005;
  /// Commanded joint travel [rad] (the largest joint's) over which q reads bitwise the same:
  /// the state is frozen, fault. A moving arm's encoders change every period.
  double q_frozen_motion = 0.002;
  /// A force reading older than this stops motion along the probe axis and teleop [s]
  /// (the robot's wrench estimate arrives every 1 ms).
  double force_timeout = 0.01;
  /// A force reading missing this long in motion: fault, and the probe leaves the skin [s].
  double force_lost = 0.1;
  /// Hard tier: a contact force above this multiple of the controller's cap is a fault [-].
  double hard_cap_factor = 1.5;
  /// The slowest retraction, whatever the controller's retract_speed [m/s]: on the way off the
  /// skin and in a fault.
  double retract_floor = 0.02;
  /// The retraction above the cap [m/s], at least retract_floor, at most max_linear_speed. A
  /// speed that grew with the excess (retract_floor plus 5 mm/s per N) matched a body rising
  /// 40 mm/s into the probe only 4 N above the cap (the session sweep's body-rises fault: up to
  /// 13.9 N against 10 N; 10.9 N at 50 mm/s). Faster is not safer: at the arm's 1.5-1.8 m/s the
  /// probe left and met the skin again harder (the combined sweep, FR3 joint: 29.6 N against 25).
  double cap_retract_speed = 0.05;
  /// No new normal for this long: the tilt is held and teleop stops; the force law goes on [s].
  double perception_hold = 0.25;
  /// No new normal for this long: fault, and the probe leaves the skin [s].
  double perception_lost = 1.0;
  /// No new frame for this long: the laws run anyway, without a normal or a distance [s].
  double stale_after = 0.1;
  /// A frame captured longer ago than this is not used [s]; the probe's pose at the capture
  /// time must still be in the session's pose history (kPoseHistory periods).
  double frame_max_age = 0.25;
  /// Half-extent of the box around the tip's start position, base-frame axes [m]: leaving it
  /// is a fault.
  double travel_box = 0.15;
  /// After the finish request (or a fault), the probe retracts along its axis until the force
  /// has been below the contact force over this much travel [m].
  double leave_clearance = 0.01;
  /// The probe face's half extents along probe x and y [m] (a C1-6-sized head, 6 x 2 cm): a
  /// retraction that turns the probe about its tip to free a joint never moves a corner of the
  /// face into the body.
  double face_half_x = 0.030;
  double face_half_y = 0.010;
  /// The retraction or the return making no progress over this long is a fault
  /// (FaultCause::kStalled) [s]: leaving, less than 5 % of retract_floor's travel; returning,
  /// the pose error (position + 0.1 m x angle) down by less than 2 %. A crawl near a
  /// singularity or a joint held at its soft limit never gets off the skin or home, and says
  /// so rather than stand still.
  double stall_time = 2.0;
  /// Farthest a retraction goes (leaving, or the fault's) from where it began [m]: past it a
  /// reading that still says contact is not believed (FaultCause::kContactPersists) and the
  /// fault's retraction ends. Skin pressed in a few cm is left well before it.
  double retract_max = 0.10;
  /// Return to the tip's start pose (both paths): gain on its pose error [1/s].
  double return_gain = 1.0;
  double return_max_speed = 0.05;     ///< tip speed bound on the return [m/s]
  /// Tip angular speed bound on the return [rad/s]. The return has no hurry: at 0.3 rad/s a
  /// return past the FR3's wrist singularity drove joint 5 to 10.2 rad/s^2 against its 10 (the
  /// session sweep, FR3 Cartesian run 85: J^+ turning under the lagging joints); 0.1 gives none.
  /// It bounds the whole return, the turn that frees a joint at its soft limit included.
  double return_max_rot = 0.1;
  double home_tolerance_pos = 0.001;  ///< tip within this of its start counts as home [m]
  double home_tolerance_rot = 0.01;   ///< probe axis within this of its start counts as home [rad]
  /// The 1 kHz stream's shares of the arm's limits.
  JointShaperSettings shaper{};
};

/// Calls f(const SettingInfo&, field&) for every described setting of `s` (const to read only).
/// The shaper's shares have lower ends below which the stream cannot follow the laws (the
/// session's sweep measures both ends of each).
template <class S, class F>
void visit_session_settings(S& s, F&& f) {
  // The timeouts of the 1 kHz readings are at least two periods: below, a reading a period old
  // is stale on most ticks (the combined sweep, force_timeout 0.1 ms: 77 N on the way home).
  f(SettingInfo{"session/q_timeout", "q-timeout", "s", "joint positions older than this: fault",
                Range::closed(0.002, 0.1)},
    s.q_timeout);
  f(SettingInfo{"session/q_frozen_motion", "q-frozen-motion", "rad",
                "commanded joint travel with q unchanged that counts as frozen: fault", Range::above(0, 0.1)},
    s.q_frozen_motion);
  f(SettingInfo{"session/force_timeout", "session-force-timeout", "s",
                "an older force reading stops motion along the probe axis and teleop", Range::closed(0.002, 0.1)},
    s.force_timeout);
  f(SettingInfo{"session/force_lost", "force-lost", "s", "force reading missing this long: fault, leave the skin",
                Range::above(0, 1)},
    s.force_lost);
  f(SettingInfo{"session/hard_cap_factor", "hard-cap-factor", "1", "contact force above this times the cap: fault",
                Range::closed(1.1, 3)},
    s.hard_cap_factor);
  f(SettingInfo{"session/retract_floor", "retract-floor", "m/s", "slowest retraction off the skin and in a fault",
                Range::closed(0.005, 0.05)},
    s.retract_floor);
  f(SettingInfo{"session/cap_retract_speed", "cap-retract-speed", "m/s", "retraction above the cap",
                Range::closed(0.005, 0.1)},
    s.cap_retract_speed);
  f(SettingInfo{"session/perception_hold", "perception-hold", "s", "no new normal this long: tilt held, teleop off",
                Range::above(0, 2)},
    s.perception_hold);
  f(SettingInfo{"session/perception_lost", "perception-lost", "s", "no new normal this long: fault, leave the skin",
                Range::above(0, 10)},
    s.perception_lost);
  f(SettingInfo{"session/stale_after", "stale-after", "s", "no new frame this long: the laws run without one",
                Range::above(0, 1)},
    s.stale_after);
  f(SettingInfo{"session/frame_max_age", "frame-max-age", "s", "a frame captured longer ago is not used",
                Range::above(0, 0.5)},
    s.frame_max_age);
  f(SettingInfo{"session/travel_box", "travel-box", "m", "half-extent of the box around the tip's start: fault outside",
                Range::above(0, 1)},
    s.travel_box);
  f(SettingInfo{"session/leave_clearance", "leave-clearance", "m", "retraction past the last contact before going home",
                Range::closed(0.002, 0.1)},
    s.leave_clearance);
  f(SettingInfo{"session/face_half_x", "face-half-x", "m",
                "probe face half extent along probe x: a turn while retracting never moves a corner into the body",
                Range::closed(0, 0.1)},
    s.face_half_x);
  f(SettingInfo{"session/face_half_y", "face-half-y", "m", "probe face half extent along probe y (as face_half_x)",
                Range::closed(0, 0.1)},
    s.face_half_y);
  f(SettingInfo{"session/stall_time", "stall-time", "s", "no progress of the retraction or return: fault after",
                Range::closed(0.2, 10)},
    s.stall_time);
  f(SettingInfo{"session/retract_max", "retract-max", "m", "farthest a retraction goes from where it began",
                Range::closed(0.01, 0.3)},
    s.retract_max);
  f(SettingInfo{"session/return_gain", "session-return-gain", "1/s", "gain of the return to the start pose",
                Range::above(0, 10)},
    s.return_gain);
  f(SettingInfo{"session/return_max_speed", "return-max-speed", "m/s", "tip speed bound on the return",
                Range::above(0, 0.25)},
    s.return_max_speed);
  f(SettingInfo{"session/return_max_rot", "return-max-rot", "rad/s", "tip angular speed bound on the return",
                Range::above(0, 1)},
    s.return_max_rot);
  f(SettingInfo{"session/home_tolerance_pos", "home-tolerance-pos", "m", "tip distance from its start counted as home",
                Range::above(0, 0.05)},
    s.home_tolerance_pos);
  f(SettingInfo{"session/home_tolerance_rot", "home-tolerance-rot", "rad", "probe angle from its start counted as home",
                Range::above(0, 0.2)},
    s.home_tolerance_rot);
  // At most 0.9: on the Cartesian path the robot inverts the command at the joints it has
  // moved to, so the shaped accelerations come back only to about 1 % (at 1, Panda joint 5
  // reached 15.16 rad/s^2 against 15 in the session sweep).
  f(SettingInfo{"shaper/joint_fraction", "joint-fraction", "1", "share of the joint acceleration and jerk limits",
                Range::closed(0.25, 0.9)},
    s.shaper.joint_fraction);
  f(SettingInfo{"shaper/cartesian_fraction", "cartesian-fraction", "1",
                "share of the Cartesian acceleration and jerk limits", Range::closed(0.25, 1)},
    s.shaper.cartesian_fraction);
  f(SettingInfo{"shaper/cartesian_velocity_fraction", "cartesian-velocity-fraction", "1",
                "share of the Cartesian velocity limits", Range::closed(0.05, 1)},
    s.shaper.cartesian_velocity_fraction);
  f(SettingInfo{"shaper/sync_fraction", "sync-fraction", "1", "share of each joint's acceleration the twist line uses",
                Range::closed(0.5, 1)},
    s.shaper.sync_fraction);
  f(SettingInfo{"shaper/drift_fraction", "drift-fraction", "1", "share of a joint's room the drift of J^+ may take",
                Range::closed(0.25, 0.75)},
    s.shaper.drift_fraction);
}

/// Every described setting inside its range, then the rules between them and the controller's;
/// "" when all hold, else one line naming the first that does not.
template <class Scalar>
std::string validate_session(const SessionSettings& s, const ProbeControllerSettings<Scalar>& c) {
  if (std::string why = first_out_of_range([&s](auto&& f) { visit_session_settings(s, f); }); !why.empty()) return why;
  if (std::string why = validate(c); !why.empty()) return why;
  if (!(s.force_lost > s.force_timeout)) return "session/force_lost must exceed session/force_timeout";
  if (!(s.perception_lost > s.perception_hold)) return "session/perception_lost must exceed session/perception_hold";
  if (!(s.cap_retract_speed >= s.retract_floor))
    return "session/cap_retract_speed must be at least session/retract_floor";
  if (!(s.retract_floor <= c.safety.max_linear_speed))
    return "session/retract_floor must not exceed safety/max_linear_speed";
  if (!(s.frame_max_age >= s.stale_after)) return "session/frame_max_age must be at least session/stale_after";
  // The fault's retraction without a force reading goes twice the clearance past the last
  // contact, and the skin may hold the tip a few cm in.
  if (!(s.retract_max >= 2.0 * s.leave_clearance + 0.01))
    return "session/retract_max must be at least 2 x session/leave_clearance + 0.01 m";
  if (!(std::fabs(s.shaper.period - 0.001) < 1e-12)) return "shaper period must be libfranka's 1 ms";
  return {};
}

}  // namespace asee
