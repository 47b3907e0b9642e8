// SPDX-License-Identifier: MIT
// ScanSession's tick on its own: the states, the supervisor's reactions within the tick, the
// refusals and the settings it refuses, with scripted inputs (joints integrated from the joint
// path's own command, forces and frames written by the test). Its safety against an independent
// arm is the sweep's (tests/safety/session_sweep.cpp). The control binaries build with
// EIGEN_RUNTIME_NO_MALLOC live: the whole scripted scan runs with Eigen's allocations forbidden.

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "asee/core/asee2_rig.hpp"
#include "asee/pipeline/workflow.hpp"
#include "asee/session/scan_session.hpp"
#include "control/test_util.hpp"

// File-local names in a namespace of the file's own: the control tests are one unity TU.
namespace session_test {

using asee::FaultCause;
using asee::SessionState;
using asee::Status;
using Vector7 = Eigen::Matrix<double, 7, 1>;

asee::ProbeControllerSettings<double> rig_settings() {
  asee::ProbeControllerSettings<double> c;
  c.flange_T_probe = asee::asee2::flange_T_probe<double>();
  c.force.d_threshold = asee::asee2::cam1_T_probe<double>().translation().z();
  return c;
}

// The scripted world: the joints follow the joint path's command exactly; the force and the
// frames are what the test says.
struct Script {
  asee::ScanSession& session;
  asee::SessionInput in{};
  asee::SessionOutput out{};
  double t = 0;
  double next_frame = 0;
  double force = 0.1;             // [N], along the probe
  double near_dz = 0.2;            // [m]
  Eigen::Vector3f normal = Eigen::Vector3f::UnitZ();
  bool frames = true;

  explicit Script(asee::ScanSession& s) : session(s) { in.q = asee::WorkflowSettings{}.q_home; }

  void tick() {
    if (frames && t + 1e-9 >= next_frame) {
      next_frame += 1.0 / 30.0;
      asee::PerceptionSnapshot p;
      p.cam1_stamp = p.cam2_stamp = t;
      p.result.counts.cam1_in = p.result.counts.cam2_in = 100;
      p.result.estimate.status = Status::kOk;
      p.result.estimate.normal_probe = normal.normalized();
      p.result.near_dz = float(near_dz);
      session.mailbox().publish(p);
    }
    in.now = in.q_stamp = in.force_stamp = t;
    in.force_z = force;
    session.tick(in, out);
    in.request = asee::SessionRequest{};
    in.q += out.qdot * 1e-3;
    t += 1e-3;
  }
  void run(double seconds) {
    for (const double end = t + seconds; t < end - 1e-9;) tick();
  }
  // A tick of an arm that the joint guard (or a joint at its limit) holds: 1 % of the command.
  void held_tick() {
    const Vector7 q = in.q;
    tick();
    in.q = q + 0.01 * (in.q - q);
  }
  // Probe-tip velocity along the probe axis [m/s] (> 0: into the body).
  double v_axis() const { return out.tip_twist_base.head<3>().dot(session.pose().linear().col(2)); }
};

using asee_test::NoMallocScope;

asee::SessionSettings joint_path() {
  asee::SessionSettings s;
  s.path = asee::CommandPath::kJointVelocity;
  return s;
}

TEST(ScanSession, WholeScanWithoutAnAllocation) {
  static asee::ScanSession session;
  ASSERT_EQ(session.configure(rig_settings(), joint_path()), Status::kOk);
  Script w(session);
  NoMallocScope guard;
  w.run(0.2);
  EXPECT_EQ(w.out.state, SessionState::kHome);
  EXPECT_TRUE(w.out.qdot.isZero(0.0));  // at home: exactly no motion
  w.in.request.start = true;
  w.run(0.5);
  EXPECT_EQ(w.out.state, SessionState::kLanding);
  EXPECT_GT(w.v_axis(), 0.0);  // approaching on distance (eq. (4), first case)
  w.force = 2.0;               // touching: above the contact force
  w.run(0.2);
  EXPECT_EQ(w.out.state, SessionState::kScanning);
  w.in.request.finish = true;
  w.run(0.1);
  EXPECT_EQ(w.out.state, SessionState::kLeaving);
  EXPECT_LT(w.v_axis(), 0.0);  // off the skin along the normal (here the probe axis)
  w.force = 0.1;
  w.run(6.0);
  EXPECT_EQ(w.out.state, SessionState::kHome);
  EXPECT_LE((w.session.pose().translation() - w.session.start_pose().translation()).norm(),
            w.session.settings().home_tolerance_pos + 1e-4);
}

// Configures the session on the joint path, starts it and presses at 3 N: true once scanning.
bool start_scanning(Script& w) {
  if (w.session.configure(rig_settings(), joint_path()) != Status::kOk) return false;
  w.in.request.start = true;
  w.force = 3.0;
  w.run(1.0);
  return w.out.state == SessionState::kScanning;
}

TEST(ScanSession, ForceAboveTheCapRetractsInTheSameTick) {
  static asee::ScanSession session;
  Script w(session);
  ASSERT_TRUE(start_scanning(w));
  w.frames = false;  // no frame: the laws would not see the reading until stale_after
  w.force = 12.0;    // above the 10 N cap, below the 15 N hard tier
  w.tick();
  EXPECT_TRUE(w.out.flags.force_cap);
  EXPECT_EQ(w.out.status, Status::kForceCapExceeded);
  // The stream turns toward the retraction at once and moves out within a few periods.
  double v = 1;
  for (int k = 0; k < 20 && v >= 0; ++k) {
    w.tick();
    v = w.v_axis();
  }
  EXPECT_LT(v, 0.0);
  w.run(0.2);
  EXPECT_LT(w.v_axis(), -0.9 * w.session.settings().cap_retract_speed);
}

// Skin rising into the probe at 40 mm/s on 3 N/mm: 120 N/s. The cap acts on the force kCapLead
// (0.1 s) ahead: once the slope's window (20 ms) holds only the rise, the prediction is at
// least F + 6 N, past the cap, so the retraction starts within 20 ms of the rise, at 5.4 N at the
// latest (10 ms in, 4.2 N, the window's slope 65 N/s). A reading of the
// cap never comes.
TEST(ScanSession, ForceRisingFastRetractsBeforeTheCap) {
  static asee::ScanSession session;
  Script w(session);
  ASSERT_TRUE(start_scanning(w));
  w.frames = false;
  const double rate = 120.0;
  static_assert(asee::ScanSession::kCapLead >= 0.05, "the bounds below need a lead of 0.05 s or more");
  double at = -1;
  for (int k = 0; k < 100 && at < 0; ++k) {
    w.force = 3.0 + rate * 1e-3 * k;
    w.tick();
    if (w.out.flags.force_cap) at = w.force;
  }
  ASSERT_GT(at, 0.0);
  EXPECT_GE(at, 3.0 + rate * 0.005);  // the slope needs half a window
  EXPECT_LE(at, 3.0 + rate * 0.020 + 1e-9);
  EXPECT_EQ(w.out.status, Status::kForceCapExceeded);
  // The rise goes on for 40 ms more (to at most 10.2 N): the retraction holds, and the tip moves
  // out within them.
  bool held = true;
  for (int k = 0; k < 40; ++k) {
    w.force += rate * 1e-3;
    w.tick();
    held = held && w.out.flags.force_cap;
  }
  EXPECT_TRUE(held);
  EXPECT_LT(w.v_axis(), 0.0);
}

// Breathing under a resting probe, 5 mm at 0.25 Hz on 3 N/mm: at most 12 N/s, 1.2 N of lead. From 3 N to 8 N at 12 N/s, the cap stays off: the lead does not turn
// the scan's own force changes into retractions.
TEST(ScanSession, ASlowRiseDoesNotTriggerTheCap) {
  static asee::ScanSession session;
  Script w(session);
  ASSERT_TRUE(start_scanning(w));
  w.frames = false;
  bool cap = false;
  for (int k = 0; k <= 416; ++k) {
    w.force = 3.0 + 12.0 * 1e-3 * k;
    w.tick();
    cap = cap || w.out.flags.force_cap;
  }
  EXPECT_FALSE(cap);
}

// The operator's full slide with the probe held tilted 20 deg from the skin's normal (K_p = 0),
// toward the side where the slide would go into the body: the tip goes no faster into the body
// (along the normal) than without the slide, where in the tilted probe's own x-y plane it would
// add sin(20 deg) of the slide speed.
TEST(ScanSession, ASlideNeverGoesIntoTheBody) {
  const double tilt = 20.0 * 3.14159265358979 / 180.0;
  double into[2] = {0, 0}, settled[2] = {0, 0}, moved[2] = {0, 0};
  for (int slide = 0; slide < 2; ++slide) {
    static asee::ScanSession session;
    Script w(session);
    asee::ProbeControllerSettings<double> c = rig_settings();
    c.orientation.kp = 0.0;  // the probe stays tilted (validate accepts it)
    ASSERT_EQ(session.configure(c, joint_path()), Status::kOk);
    w.tick();
    // The skin's normal, fixed in the base frame: 20 deg from the start's probe axis, toward +x.
    const Eigen::Vector3d n_base = w.session.pose().linear() * Eigen::Vector3d(std::sin(tilt), 0.0, std::cos(tilt));
    const auto step = [&] {
      w.normal = (w.session.pose().linear().transpose() * n_base).cast<float>();  // as the cameras see it
      w.tick();
    };
    w.in.request.start = true;
    w.force = 3.0;
    for (int k = 0; k < 1000; ++k) step();
    ASSERT_EQ(w.out.state, SessionState::kScanning);
    w.in.joystick.x = slide;  // along probe +x: the normal's side
    into[slide] = -1.0;
    for (int k = 0; k < 500; ++k) {
      step();
      const Eigen::Vector3d v = w.out.tip_twist_base.head<3>();
      into[slide] = std::max(into[slide], v.dot(n_base));
      if (k >= 200) settled[slide] = std::max(settled[slide], v.dot(n_base));  // the slide at full speed
      moved[slide] = std::max(moved[slide], (v - v.dot(n_base) * n_base).norm());
    }
  }
  const double speed = asee::TeleopSettings{}.max_slide_speed;
  EXPECT_GT(moved[1], 0.5 * speed);  // it does slide
  // At full speed: the same as without the slide, to numerics. While the stream ramps onto it,
  // its jerk-limited joints leave the straight twist line by a little (measured: 4 % of the
  // uncut sin(tilt) share, 0.26 of 6.8 mm/s; uncut, the settled share is 7.5 mm/s).
  EXPECT_LE(settled[1], settled[0] + 1e-6 * speed) << settled[1] << " vs " << settled[0];
  EXPECT_LE(into[1], into[0] + 0.1 * speed * std::sin(tilt)) << into[1] << " vs " << into[0];
}

TEST(ScanSession, EachFaultHasItsCauseAndEndsOnlyOnReset) {
  struct Case {
    FaultCause cause;
    void (*inject)(Script&);
  };
  const Case cases[] = {
      {FaultCause::kForceHardLimit, [](Script& w) { w.force = 16.0; }},
      {FaultCause::kForceLost, [](Script& w) { w.force = std::nan(""); }},
      {FaultCause::kPerceptionLost, [](Script& w) { w.frames = false; }},
      {FaultCause::kStopRequested, [](Script& w) { w.in.request.stop = true; }},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(asee::to_string(c.cause));
    static asee::ScanSession session;
    Script w(session);
    ASSERT_TRUE(start_scanning(w));
    c.inject(w);
    w.run(1.5);
    EXPECT_EQ(w.out.state, SessionState::kFault);
    EXPECT_EQ(w.out.fault, c.cause);
    EXPECT_EQ(w.out.status, Status::kFault);
    w.force = 0.1;
    w.frames = true;
    w.run(3.0);  // the safe motion ends, then rest
    EXPECT_TRUE(w.out.qdot.isZero(0.0));
    EXPECT_EQ(w.out.state, SessionState::kFault);  // no reset asked: still a fault
    w.in.request.reset_fault = true;
    w.tick();
    EXPECT_EQ(w.out.state, SessionState::kHome);
  }
}

// After the finish a force reading that keeps saying contact (a drifted zero) does not retract
// the probe for ever: past retract_max from where the retraction began, kContactPersists and
// rest.
TEST(ScanSession, AContactThatPersistsPastRetractMaxIsAFault) {
  static asee::ScanSession session;
  Script w(session);
  ASSERT_TRUE(start_scanning(w));
  const Eigen::Vector3d from = w.session.pose().translation();
  w.in.request.finish = true;
  w.force = 2.0;  // above the 1 N contact force, in the air
  w.run(8.0);
  EXPECT_EQ(w.out.state, SessionState::kFault);
  EXPECT_EQ(w.out.fault, FaultCause::kContactPersists);
  EXPECT_TRUE(w.out.qdot.isZero(0.0));
  const double went = (w.session.pose().translation() - from).norm();
  EXPECT_GT(went, w.session.settings().retract_max);
  // Stopped within a few periods of the bound at the retraction's speed (braking included).
  EXPECT_LT(went, w.session.settings().retract_max + 0.01);
}

// One noisy reading at the contact force in every four, in the air, neither holds the
// retraction on nor counts as touching: the return ends home.
TEST(ScanSession, ANoisyReadingInTheAirDoesNotHoldTheRetraction) {
  static asee::ScanSession session;
  Script w(session);
  ASSERT_TRUE(start_scanning(w));
  w.in.request.finish = true;
  w.force = 0.1;
  for (int k = 0; k < 8000 && w.out.state != SessionState::kHome; ++k) {
    w.force = k % 4 == 0 ? 1.2 : 0.1;  // above the 1 N contact force every 4th tick
    w.tick();
  }
  EXPECT_EQ(w.out.state, SessionState::kHome);
}

// The return that keeps meeting the skin (a fourth touch on the way home) and the retraction of
// an arm that barely follows its command (held by a hand, 1 % of the command) each end in
// kStalled, with the arm at rest.
TEST(ScanSession, NoProgressOffTheSkinOrHomeIsAStallFault) {
  for (const bool held : {false, true}) {
    SCOPED_TRACE(held ? "held arm" : "touching on the way home");
    static asee::ScanSession session;
    Script w(session);
    ASSERT_TRUE(start_scanning(w));
    w.in.request.finish = true;
    int touches = 0;
    double stalled_at = -1;
    const double finish = w.t;
    for (int k = 0; k < 15000 && w.out.state != SessionState::kFault; ++k) {
      if (held) {
        w.force = 3.0;  // still on the skin: the retraction goes on
        w.held_tick();
      } else {
        // Touching again each time the return begins; off the skin once it retracts.
        if (w.out.state == SessionState::kReturning && w.force < 1.0) {
          w.force = 2.0;
          ++touches;
        } else if (w.out.state == SessionState::kLeaving && w.force > 1.0 && w.t - finish > 0.05) {
          w.force = 0.1;
        }
        w.tick();
      }
      if (w.out.state == SessionState::kFault) stalled_at = w.t;
    }
    EXPECT_EQ(w.out.state, SessionState::kFault);
    EXPECT_EQ(w.out.fault, FaultCause::kStalled);
    EXPECT_EQ(w.out.status, Status::kFault);
    if (held) {
      // A window of stall_time without progress, after at most one window already begun.
      EXPECT_GE(stalled_at - finish, w.session.settings().stall_time);
      EXPECT_LE(stalled_at - finish, 2.0 * w.session.settings().stall_time + 0.01);
    } else {
      EXPECT_EQ(touches, 4);  // three more returns were tried, the fourth touch ends it
    }
    w.force = 0.1;
    w.run(1.0);
    EXPECT_TRUE(w.out.qdot.isZero(0.0));
    EXPECT_EQ(w.out.state, SessionState::kFault);
  }
}

// A probe that never touched the skin since the start has nothing to leave: when its
// retraction is held for stall_time (a landing the guard stopped short of the skin near a
// singularity), it returns home from there instead of faulting; still held, that return stalls.
TEST(ScanSession, ALeavingThatNeverTouchedTheSkinReturnsHomeWhenHeld) {
  static asee::ScanSession session;
  Script w(session);
  w.in.request.start = true;
  w.run(0.3);
  ASSERT_EQ(w.out.state, SessionState::kLanding);  // in the air (0.1 N), 20 cm above the skin
  w.in.request.finish = true;
  const double finish = w.t;
  double returning_at = -1;
  for (int k = 0; k < 6000 && returning_at < 0; ++k) {
    w.held_tick();
    ASSERT_NE(w.out.state, SessionState::kFault) << w.t;
    if (w.out.state == SessionState::kReturning) returning_at = w.t;
  }
  const double T = w.session.settings().stall_time;
  ASSERT_GT(returning_at, 0.0);
  EXPECT_GE(returning_at - finish, T);
  EXPECT_LE(returning_at - finish, 2.0 * T + 0.01);
  for (int k = 0; k < 6000 && w.out.state == SessionState::kReturning; ++k) w.held_tick();
  EXPECT_EQ(w.out.state, SessionState::kFault);
  EXPECT_EQ(w.out.fault, FaultCause::kStalled);
  // One that touched it faults at once (NoProgressOffTheSkinOrHomeIsAStallFault); a free arm
  // that never touched it leaves and goes home.
  static asee::ScanSession free_session;
  Script f(free_session);
  f.in.request.start = true;
  f.run(0.3);
  f.in.request.finish = true;
  for (int k = 0; k < 20000 && f.out.state != SessionState::kHome; ++k) f.tick();
  EXPECT_EQ(f.out.state, SessionState::kHome);
  EXPECT_EQ(f.out.fault, FaultCause::kNone);
}

TEST(ScanSession, StaleOrFrozenJointsBrake) {
  for (const bool frozen : {false, true}) {
    SCOPED_TRACE(frozen ? "frozen" : "stale");
    static asee::ScanSession session;
    ASSERT_EQ(session.configure(rig_settings(), joint_path()), Status::kOk);
    Script w(session);
    w.in.request.start = true;
    w.run(0.3);
    ASSERT_EQ(w.out.state, SessionState::kLanding);
    const Vector7 stuck = w.in.q;
    const double stamp = w.t;
    for (int k = 0; k < 300 && w.out.state != SessionState::kFault; ++k) {
      w.in.q = stuck;
      w.in.now = w.in.force_stamp = w.t;
      w.in.q_stamp = frozen ? w.t : stamp;
      w.in.force_z = w.force;
      w.session.tick(w.in, w.out);
      w.t += 1e-3;
    }
    EXPECT_EQ(w.out.fault, frozen ? FaultCause::kRobotStateFrozen : FaultCause::kRobotStateStale);
    if (!frozen) {
      EXPECT_NEAR(w.t - stamp, w.session.settings().q_timeout + 1e-3, 1.5e-3);
    }
  }
}

TEST(ScanSession, RefusesAStartInsideASoftBand) {
  static asee::ScanSession session;
  ASSERT_EQ(session.configure(rig_settings(), joint_path()), Status::kOk);
  Script w(session);
  const asee::RobotModel m = asee::panda_model();
  w.in.q(3) = m.q_max[3] - 0.01;  // joint 4, 0.01 rad from its limit: inside the 0.05 rad band
  w.in.request.start = true;
  w.tick();
  EXPECT_TRUE(w.out.flags.start_refused);
  EXPECT_EQ(w.out.state, SessionState::kHome);
  EXPECT_EQ(w.out.status, Status::kJointLimit);
  EXPECT_NE(std::string(session.refusal()).find("joint 4 at "), std::string::npos) << session.refusal();
  w.run(0.1);
  EXPECT_TRUE(w.out.qdot.isZero(0.0));
}

TEST(ScanSession, ValidateNamesTheSettingItRefuses) {
  const auto c = rig_settings();
  asee::SessionSettings s;
  EXPECT_EQ(asee::validate_session(s, c), "");
  s.shaper.cartesian_fraction = 0.1;
  EXPECT_NE(asee::validate_session(s, c).find("shaper/cartesian_fraction"), std::string::npos);
  s = asee::SessionSettings{};
  s.perception_lost = 0.1;
  EXPECT_NE(asee::validate_session(s, c).find("session/perception_lost must exceed"), std::string::npos);
  s = asee::SessionSettings{};
  s.retract_floor = 0.04;
  auto c2 = c;
  c2.safety.max_linear_speed = 0.03;
  c2.safety.retract_speed = 0.01;
  EXPECT_NE(asee::validate_session(s, c2).find("session/retract_floor"), std::string::npos);
  static asee::ScanSession session;
  s.shaper.cartesian_fraction = 0.1;
  EXPECT_EQ(session.configure(c, s), Status::kInvalidArgument);
}

// ControlInput::normal_smoothed: the caller's mean replaces the moving average.
TEST(ProbeController, ASmoothedNormalReplacesTheMovingAverage) {
  asee::ProbeController<double> ctrl(rig_settings());
  asee::ControlInput<double> in;
  asee::ControlOutput<double> out;
  in.q = asee::WorkflowSettings{}.q_home;
  in.force_z = 0.0;
  in.force_time = 0.0;
  in.near_dz = 0.2;
  in.dt = 1.0 / 30.0;
  in.normal_valid = true;
  in.normal_smoothed = true;
  // Three frames leaning toward +x, then one toward -x: the window-7 moving average would still
  // lean toward +x (mean n_x ~ +0.07: omega_y > 0); the caller's mean replaces it (omega_y < 0).
  for (int k = 0; k < 4; ++k) {
    in.normal_probe = Eigen::Vector3d(k < 3 ? 0.1 : -0.02, 0.0, 1.0).normalized();
    in.normal_time = in.now = in.force_time = k / 30.0;
    ctrl.update(in, out);
  }
  EXPECT_LT(out.twist_body(4), 0.0);  // omega_y < 0 turns z toward -x (eq. (2))
  in.normal_smoothed = false;
  asee::ProbeController<double> plain(rig_settings());
  for (int k = 0; k < 4; ++k) {
    in.normal_probe = Eigen::Vector3d(k < 3 ? 0.1 : -0.02, 0.0, 1.0).normalized();
    in.normal_time = in.now = in.force_time = k / 30.0;
    plain.update(in, out);
  }
  EXPECT_GT(out.twist_body(4), 0.0);  // the same frames through the moving average
}

}  // namespace session_test
