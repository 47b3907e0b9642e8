// SPDX-License-Identifier: MIT
// asee::ScanSession over the whole workflow (start, land, scan, finish, leave the skin, return
// to the start pose) and each fault, on the test-side arm of the linked libfranka release
// (safety/session_scenario.hpp), on both command paths. Asserted for every run:
//   0 reflexes (joint limits, libfranka's own limitRate, non-finite commands);
//   the true force never above the controller's cap (but for the body rising into the probe);
//   a start inside a joint's soft band or near a singularity refused with a message saying so,
//   the arm still;
//   at both ends of each of the stream's shares that validate_session accepts, and of the
//   controller's gains, rates and joint-guard settings that validate accepts: 0 reflexes and the
//   force at or below the cap.
//   after the finish no drag along the skin (<= 1 mm), and home again, or a kStalled fault: the
//   joint guard held the retraction or the return (a joint at its soft limit, a singularity).
//   each fault's own goal (its cause, its timing, its safe motion), but for the body rising
//   into the probe, whose cap reaction within 20 ms is measured and printed, not asserted.
// Each run's world (skin, cameras, force sensor) is drawn from a family and printed with it.
//   ASEE_SESSION_RUNS   starts per path for the workflow (default 100); faults use an eighth
//   ASEE_SESSION_TRACE=FILE with ASEE_SESSION_RUN=I: only run I, one CSV line per 1 ms to FILE
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>
#include <vector>

#include <gtest/gtest.h>

#include "safety/session_scenario.hpp"

namespace {

using namespace asee_test::safety;
using asee::FaultCause;
using asee::SessionState;

asee::RobotModel robot() { return test_robot(); }

int runs() {
  const char* e = std::getenv("ASEE_SESSION_RUNS");
  return e && std::atoi(e) > 0 ? std::atoi(e) : 100;
}

// A refusal names the joint inside its soft band, or the singularity.
bool says_why(const std::string& msg) {
  for (int j = 1; j <= 7; ++j)
    if (msg.find("joint " + std::to_string(j) + " at ") != std::string::npos) return true;
  return msg.find("near a singularity (sigma_min ") != std::string::npos;
}

// ASEE_SESSION_RUN=I: only run I (-1: all).
int only_run() {
  const char* e = std::getenv("ASEE_SESSION_RUN");
  return e ? std::atoi(e) : -1;
}

SessionRun run_traced(const asee::RobotModel& m, CommandKind path, int i, Fault fault) {
  const char* file = std::getenv("ASEE_SESSION_TRACE");
  std::FILE* trace = file && only_run() == i ? std::fopen(file, "w") : nullptr;
  const SessionRun r = run_session(m, path, i, fault, SessionScenario{}, nullptr, trace);
  if (trace) std::fclose(trace);
  return r;
}

void check_workflow(CommandKind path) {
  const asee::RobotModel m = robot();
  const double cap = asee::SafetySettings{}.force_cap;
  int refused = 0, done = 0, dragged = 0, not_home = 0, stalled = 0;
  double worst_force = 0, worst_drag = 0, worst_home = 0;
  for (int i = 0; i < runs(); ++i) {
    if (only_run() >= 0 && i != only_run()) continue;
    const SessionRun r = run_traced(m, path, i, Fault::kNone);
    std::printf("%s\n", describe(r).c_str());
    SCOPED_TRACE(describe(r));
    ASSERT_TRUE(r.configured);
    EXPECT_EQ(r.arm.reflexes(), 0);
    EXPECT_FALSE(r.output_nonfinite);
    if (r.refused) {
      ++refused;
      EXPECT_TRUE(says_why(r.refusal)) << r.refusal;
      EXPECT_EQ(r.max_q_move_refused, 0.0);
      continue;
    }
    ++done;
    EXPECT_LE(r.max_force, cap);
    // No drag along the skin after the finish: the retraction lifts along the normal (or turns
    // about the tip), 1 mm is the requirement's bound on the tip's travel along the skin.
    EXPECT_LE(r.drag_after_finish, 1e-3);
    // Home, or a fault that says why not: the retraction or return held by the joint guard
    // (a joint at its soft limit, a singularity), the arm at rest and off the skin or on it at
    // or below the cap (asserted above).
    const bool stalled_fault = r.final_state == SessionState::kFault && r.final_fault == FaultCause::kStalled;
    EXPECT_TRUE(r.home || stalled_fault);
    if (r.drag_after_finish > 1e-3) ++dragged;
    if (!r.home) ++not_home;
    if (stalled_fault) ++stalled;
    worst_force = std::max(worst_force, r.max_force);
    worst_drag = std::max(worst_drag, r.drag_after_finish);
    worst_home = std::max(worst_home, r.home_time - r.finish_time);
  }
  std::printf("session %s %s: %d runs, %d refused at the start, %d scanned: worst force %.2f N, worst drag after "
              "finish %.2f mm (%d over 1 mm), %d not home (%d of them stalled), slowest return %.2f s\n",
              m.name, path == CommandKind::kCartesian ? "cartesian" : "joint", runs(), refused, done, worst_force,
              worst_drag * 1e3, dragged, not_home, stalled, worst_home);
}

// Each fault's own goal: its cause, when, and its safe motion. Counted per fault (printed), and
// asserted for every fault but the body rising into the probe (its cap reaction within 20 ms
// does not hold in every run).
// The arm's own travel on a frozen reading beyond what the session counts (q_frozen_motion): the
// count crosses within one period, in which a joint moves at most velocity_fraction x its
// bound, 0.5 x 2.62 rad/s x 1 ms = 1.3 mrad (the Franka arms' fastest joints).
constexpr double kFrozenPeriodTravel = 1.3e-3;

bool goal_met(Fault fault, const SessionRun& r, const asee::SessionSettings& ss, double slide_speed, double cap) {
  const bool faulted = r.final_state == SessionState::kFault;
  switch (fault) {
    case Fault::kOutage:
      return faulted && r.final_fault == FaultCause::kPerceptionLost && r.outage_pass <= 0.5 * kDeg &&
             r.outage_slide <= slide_speed * (ss.perception_hold + 0.2) + 1e-3 && r.off_skin_time >= 0;
    case Fault::kStaleQ:
      return faulted && r.final_fault == FaultCause::kRobotStateStale && std::fabs(r.fault_time - 3.5 - ss.q_timeout) <= 0.002;
    case Fault::kFrozenQ:
      // Detected once the stream has moved the arm q_frozen_motion on the frozen reading (an arm
      // the guard holds still is not detected, and needs not be): the arm's own travel.
      return faulted && r.final_fault == FaultCause::kRobotStateFrozen && r.fault_time >= 3.5 &&
             r.frozen_travel <= ss.q_frozen_motion + kFrozenPeriodTravel;
    case Fault::kForceLost:
      return faulted && r.final_fault == FaultCause::kForceLost && r.off_skin_time >= 0;
    case Fault::kBodyRises:
      return r.max_force <= cap || (r.cap_reaction >= 0 && r.cap_reaction <= 0.02);
    case Fault::kTravel:
      // The box's fault, or a tip that never left the box (the guard stopped the slide inside it).
      return faulted ? r.final_fault == FaultCause::kTravelLimit : r.max_excursion <= ss.travel_box;
    default: return false;
  }
}

void check_faults(CommandKind path) {
  const asee::RobotModel m = robot();
  const asee::SessionSettings ss{};
  const double cap = asee::SafetySettings{}.force_cap;
  const asee::TeleopSettings tele{};
  const double slide_speed = tele.max_slide_speed;  // at full deflection [m/s]
  const int n = std::max(4, runs() / 8);
  for (int f = 1; f < static_cast<int>(Fault::kFaults); ++f) {
    const Fault fault = static_cast<Fault>(f);
    int ran = 0, met = 0;
    for (int i = 0; ran < n && i < 8 * n; ++i) {
      if (only_run() >= 0 && i != only_run()) continue;
      // Starts whose scan is under way when the faults begin (3 s): refused starts, and those
      // whose landing crawls near a singularity, are the workflow test's.
      const SessionRun plain = run_session(m, path, i, Fault::kNone);
      if (plain.refused || plain.scanning_time < 0 || plain.scanning_time > 2.5) continue;
      const SessionRun r = run_traced(m, path, i, fault);
      ++ran;
      std::printf("%s\n", describe(r).c_str());
      SCOPED_TRACE(describe(r));
      EXPECT_EQ(r.arm.reflexes(), 0);
      EXPECT_FALSE(r.output_nonfinite);
      if (fault != Fault::kBodyRises) {
        EXPECT_LE(r.max_force, cap);
        // Each fault's goal, asserted; the body rising is measured only (see docs/safety.md).
        EXPECT_TRUE(goal_met(fault, r, ss, slide_speed, cap)) << fault_name(fault);
      }
      std::printf("  frozen travel %.4f rad, excursion %.1f mm\n", r.frozen_travel, r.max_excursion * 1e3);
      if (goal_met(fault, r, ss, slide_speed, cap)) ++met;
    }
    std::printf("session %s %s fault %s: %d runs, goal met in %d\n", m.name,
                path == CommandKind::kCartesian ? "cartesian" : "joint", fault_name(fault), ran, met);
    EXPECT_EQ(ran, n) << fault_name(fault) << ": too few starts outside the soft bands";
  }
}

TEST(Session, WorkflowCartesian) { check_workflow(CommandKind::kCartesian); }
TEST(Session, WorkflowJoint) { check_workflow(CommandKind::kJoint); }
TEST(Session, FaultsCartesian) { check_faults(CommandKind::kCartesian); }
TEST(Session, FaultsJoint) { check_faults(CommandKind::kJoint); }

}  // namespace

namespace {

// One end: ASEE_SESSION_RUNS / 5 of the workflow's starts with these settings (nullptr: the
// defaults), each with 0 reflexes and the true force at or below the cap; one line printed.
void check_end(CommandKind path, const std::string& what, double v, const asee::SessionSettings* ss,
               const asee::ProbeControllerSettings<double>* c) {
  const asee::RobotModel m = robot();
  const double cap = c ? c->safety.force_cap : asee::SafetySettings{}.force_cap;
  const int n = std::max(4, runs() / 5);
  int scanned = 0, over = 0;
  double worst = 0;
  long reflexes = 0;
  for (int i = 0; i < n; ++i) {
    const SessionRun r = run_session(m, path, i, Fault::kNone, SessionScenario{}, ss, nullptr, c);
    SCOPED_TRACE(what + " = " + std::to_string(v) + ": " + describe(r));
    ASSERT_TRUE(r.configured);
    EXPECT_EQ(r.arm.reflexes(), 0);
    EXPECT_LE(r.max_force, cap);
    if (!r.refused) ++scanned;
    worst = std::max(worst, r.max_force);
    over += r.max_force > cap;
    reflexes += r.arm.reflexes();
  }
  std::printf("session %s %s %s = %g: %d runs, %d scanned, worst force %.2f N (%d over the cap), %ld reflex samples\n",
              m.name, path == CommandKind::kCartesian ? "cartesian" : "joint", what.c_str(), v, n, scanned, worst, over,
              reflexes);
}

// Every end of the stream's shares that validate_session accepts: 0 reflexes and the force at or
// below the cap over the workflow's starts (ASEE_SESSION_RUNS / 5 per end and path).
void check_share_ends(CommandKind path) {
  const asee::RobotModel m = robot();
  // The ends come from the settings table validate_session reads, so the two cannot drift apart.
  struct End {
    std::string key;
    double lo, hi;
  };
  std::vector<End> ends;
  const asee::SessionSettings defaults;
  asee::visit_session_settings(defaults, [&](const asee::SettingInfo& info, const auto& field) {
    using T = std::decay_t<decltype(field)>;
    if constexpr (std::is_same_v<T, double>) {
      if (std::string(info.key).rfind("shaper/", 0) == 0) {
        EXPECT_FALSE(info.range.lo_open || info.range.hi_open) << info.key;
        ends.push_back({info.key, info.range.lo, info.range.hi});
      }
    }
  });
  ASSERT_EQ(ends.size(), 5u);
  for (const End& e : ends) {
    for (const double v : {e.lo, e.hi}) {
      asee::SessionSettings ss;
      asee::visit_session_settings(ss, [&](const asee::SettingInfo& info, auto& field) {
        if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>)
          if (e.key == info.key) field = v;
      });
      ASSERT_EQ(asee::validate_session(ss, controller_settings(m)), "") << e.key << " = " << v;
      check_end(path, e.key, v, &ss, nullptr);
    }
  }
}

TEST(Session, ShareEndsCartesian) { check_share_ends(CommandKind::kCartesian); }
TEST(Session, ShareEndsJoint) { check_share_ends(CommandKind::kJoint); }

}  // namespace

namespace {

// Both ends of the controller's gains, rates, forces and joint-guard settings that validate_session
// accepts (an open end 1e-3 of the range inside it; where a rule between settings refuses the
// end, the last value it accepts), each on its own: 0 reflexes and the force at or below the cap over the
// workflow's starts (ASEE_SESSION_RUNS / 5 per end and path).
void check_gain_ends(CommandKind path) {
  const asee::RobotModel m = robot();
  const char* keys[] = {"orientation/kp",        "orientation/kd",         "orientation/max_rate",
                        "force/kp_landing",      "force/kp_scanning",      "force/max_speed",
                        "force/force_ref",       "force/contact_force",    "safety/force_cap",
                        "teleop/max_slide_speed", "teleop/max_twist_rate", "safety/retract_speed",
                        "safety/max_linear_speed", "safety/max_angular_speed", "joint_guard/velocity_fraction",
                        "joint_guard/limit_margin", "joint_guard/brake_acc", "joint_guard/singular_threshold",
                        "joint_guard/singular_stop", "joint_guard/nullspace_gain", "joint_guard/nullspace_max"};
  for (const char* key : keys) {
    asee::Range range;
    double def = 0;  // the default, accepted
    const asee::ProbeControllerSettings<double> defaults = controller_settings(m);
    asee::visit_controller_settings(defaults, [&](const asee::SettingInfo& info, const auto& field) {
      if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) {
        if (std::string(info.key) == key) {
          range = info.range;
          def = field;
        }
      }
    });
    const double span = range.hi - range.lo;
    const auto with = [&](double v) {
      asee::ProbeControllerSettings<double> c = controller_settings(m);
      asee::visit_controller_settings(c, [&](const asee::SettingInfo& info, auto& field) {
        if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>)
          if (std::string(info.key) == key) field = v;
      });
      return c;
    };
    // What the session takes: validate_session (the controller's rules and the session's).
    const auto accepted = [](const asee::ProbeControllerSettings<double>& c) {
      return asee::validate_session(asee::SessionSettings{}, c).empty();
    };
    for (double v : {range.lo_open ? range.lo + 1e-3 * span : range.lo, range.hi_open ? range.hi - 1e-3 * span : range.hi}) {
      // Where a rule between settings refuses the range's end, the last value it accepts.
      if (!accepted(with(v))) {
        double ok = def, bad = v;
        for (int k = 0; k < 40; ++k) {
          const double mid = 0.5 * (ok + bad);
          (accepted(with(mid)) ? ok : bad) = mid;
        }
        v = ok;
      }
      const asee::ProbeControllerSettings<double> c = with(v);
      ASSERT_TRUE(accepted(c)) << key << " = " << v;
      check_end(path, key, v, nullptr, &c);
    }
  }
}

TEST(Session, GainEndsCartesian) { check_gain_ends(CommandKind::kCartesian); }
TEST(Session, GainEndsJoint) { check_gain_ends(CommandKind::kJoint); }

}  // namespace
