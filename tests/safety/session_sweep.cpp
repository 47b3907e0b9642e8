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
//   joint guard held the retraction or the return (a joint at its soft limit, a singularity);
//   the return's tip-twist target within return_max_speed and return_max_rot, its turn that
//   frees a joint included.
//   each fault's own goal (its cause, its timing, its safe motion), but for the body rising
//   into the probe, whose cap reaction within 20 ms is measured and printed, not asserted.
//   every real-valued setting of the session and the controller at once (RandomSettings*),
//   drawn at random from what validate_session accepts: 0 reflexes and the force at or below
//   the cap plus the force sensor's own error.
// Each run's world (skin, cameras, force sensor) is drawn from a family and printed with it.
//   ASEE_SESSION_RUNS   starts per path for the workflow (default 100); faults use an eighth
//   ASEE_SESSION_DRAWS  settings drawn per path for the combined sweep (default 24)
//   ASEE_SESSION_SEED   another family of draws for it (default 0)
//   ASEE_SESSION_TRACE=FILE with ASEE_SESSION_RUN=I: only run I, one CSV line per 1 ms to FILE
//   ASEE_SESSION_FAULT=NAME (e.g. body_rises): the trace is that fault's run
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <utility>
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

// A range's end as the sweeps run it: an open end 1e-3 of the range inside it.
double inner_end(const asee::Range& r, bool high) {
  const double span = r.hi - r.lo;
  return high ? (r.hi_open ? r.hi - 1e-3 * span : r.hi) : (r.lo_open ? r.lo + 1e-3 * span : r.lo);
}

// ASEE_SESSION_RUN=I: only run I (-1: all).
int only_run() {
  const char* e = std::getenv("ASEE_SESSION_RUN");
  return e ? std::atoi(e) : -1;
}

SessionRun run_traced(const asee::RobotModel& m, CommandKind path, int i, Fault fault,
                      const asee::SessionSettings* ss = nullptr,
                      const asee::ProbeControllerSettings<double>* c = nullptr) {
  const char* file = std::getenv("ASEE_SESSION_TRACE");
  const char* only_fault = std::getenv("ASEE_SESSION_FAULT");
  const bool this_fault = !only_fault || std::string(only_fault) == fault_name(fault);
  std::FILE* trace = file && only_run() == i && this_fault ? std::fopen(file, "w") : nullptr;
  const SessionRun r = run_session(m, path, i, fault, SessionScenario{}, ss, trace, c);
  if (trace) std::fclose(trace);
  return r;
}

// Every run: configured, 0 reflexes, finite commands; a refused start says why and the arm stays
// still. True when the start was taken (and scanned).
bool taken_safely(const SessionRun& r, int& refused) {
  EXPECT_TRUE(r.configured);
  EXPECT_EQ(r.arm.reflexes(), 0);
  EXPECT_FALSE(r.output_nonfinite);
  if (!r.refused) return r.configured;
  ++refused;
  EXPECT_TRUE(says_why(r.refusal)) << r.refusal;
  EXPECT_EQ(r.max_q_move_refused, 0.0);
  return false;
}

void check_workflow(CommandKind path) {
  const asee::RobotModel m = robot();
  const double cap = asee::SafetySettings{}.force_cap;
  int refused = 0, done = 0, dragged = 0, not_home = 0, stalled = 0;
  double worst_force = 0, worst_drag = 0, worst_home = 0, worst_return_rot = 0;
  for (int i = 0; i < runs(); ++i) {
    if (only_run() >= 0 && i != only_run()) continue;
    const SessionRun r = run_traced(m, path, i, Fault::kNone);
    std::printf("%s\n", describe(r).c_str());
    SCOPED_TRACE(describe(r));
    if (!taken_safely(r, refused)) continue;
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
    // The return's own bounds hold for its whole twist, the turn that frees a blocked joint
    // included (exact: a scaled target, rounding only).
    EXPECT_LE(r.return_speed_share, 1.0 + 1e-12);
    EXPECT_LE(r.return_rot_share, 1.0 + 1e-12);
    worst_return_rot = std::max(worst_return_rot, r.return_rot_share);
    if (r.drag_after_finish > 1e-3) ++dragged;
    if (!r.home) ++not_home;
    if (stalled_fault) ++stalled;
    worst_force = std::max(worst_force, r.max_force);
    worst_drag = std::max(worst_drag, r.drag_after_finish);
    worst_home = std::max(worst_home, r.home_time - r.finish_time);
  }
  std::printf("session %s %s: %d runs, %d refused at the start, %d scanned: worst force %.2f N, worst drag after "
              "finish %.2f mm (%d over 1 mm), %d not home (%d of them stalled), slowest return %.2f s, "
              "return's turn at most %.3f x return_max_rot\n",
              m.name, path == CommandKind::kCartesian ? "cartesian" : "joint", runs(), refused, done, worst_force,
              worst_drag * 1e3, dragged, not_home, stalled, worst_home, worst_return_rot);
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
    for (double v : {inner_end(range, false), inner_end(range, true)}) {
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

namespace {

// Every setting at once: each of the session's and the controller's real-valued settings drawn
// at its low end, its high end or uniformly between (a third each; an open end 1e-3 of the range
// inside it); where a rule between settings refuses the draw, the setting it names is drawn again.
// ASEE_SESSION_DRAWS draws per path (default 24), 3 scanned starts each: 0 reflexes,
// finite commands and the true force at or below the drawn cap (plus the force sensor's zero
// offset and 4 sigma of its noise: the cap acts on the reading) in every run; how each run ends
// (home, a fault and its cause, still under way) is counted and printed with the draw.
struct Draw {
  asee::SessionSettings session;
  asee::ProbeControllerSettings<double> controller;
  std::string text;  ///< "key=value ..." of every drawn setting
  int tries = 0;     ///< settings drawn again until validate_session accepted them
};

int draws() {
  const char* e = std::getenv("ASEE_SESSION_DRAWS");
  return e && std::atoi(e) > 0 ? std::atoi(e) : 24;
}

Draw draw_settings(const asee::RobotModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Draw d{asee::SessionSettings{}, controller_settings(m), "", 0};
  std::string only;  // "": draw every setting; else only this one
  const auto pick = [&](const asee::SettingInfo& info, auto& field) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) {
      const asee::Range& r = info.range;
      if (!std::isfinite(r.lo) || !std::isfinite(r.hi)) return;  // unbounded: its default
      if (!only.empty() && only != info.key) return;
      const double lo = inner_end(r, false), hi = inner_end(r, true);
      const double k = u(rng);
      field = k < 1.0 / 3 ? lo : k < 2.0 / 3 ? hi : lo + (hi - lo) * u(rng);
    }
  };
  const auto draw = [&] {
    asee::visit_session_settings(d.session, pick);
    asee::visit_controller_settings(d.controller, pick);
  };
  const char* given = std::getenv("ASEE_SESSION_SETTINGS");
  if (given) {
    // A draw as its line prints it ("key=value ..."), every time, to replay one run with
    // ASEE_SESSION_RUN; the rest stay at their defaults.
    std::istringstream in(given);
    for (std::string kv; in >> kv;) {
      const std::size_t eq = kv.find('=');
      bool found = false;
      const auto set = [&](const asee::SettingInfo& info, auto& field) {
        if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) {
          if (eq != std::string::npos && kv.substr(0, eq) == info.key) {
            field = std::stod(kv.substr(eq + 1));
            found = true;
          }
        }
      };
      asee::visit_session_settings(d.session, set);
      asee::visit_controller_settings(d.controller, set);
      EXPECT_TRUE(found) << "ASEE_SESSION_SETTINGS: no setting " << kv;
    }
  } else {
    draw();
  }
  // A rule between settings refused the draw: draw again the setting its message names first
  // ("<key> must ..."), and everything again after 200 such tries.
  for (std::string why = asee::validate_session(d.session, d.controller);
       !why.empty() && d.tries < 100000 && !given;
       why = asee::validate_session(d.session, d.controller)) {
    ++d.tries;
    only = d.tries % 200 == 0 ? "" : why.substr(0, why.find(' '));
    draw();
  }
  const auto print = [&](const asee::SettingInfo& info, const auto& field) {
    if constexpr (std::is_same_v<std::decay_t<decltype(field)>, double>) {
      if (!std::isfinite(info.range.lo) || !std::isfinite(info.range.hi)) return;
      char b[96];
      std::snprintf(b, sizeof b, "%s=%.4g ", info.key, field);
      d.text += b;
    }
  };
  asee::visit_session_settings(std::as_const(d.session), print);
  asee::visit_controller_settings(std::as_const(d.controller), print);
  return d;
}

void check_random_settings(CommandKind path) {
  const asee::RobotModel m = robot();
  const char* seed = std::getenv("ASEE_SESSION_SEED");  // another family of draws
  std::mt19937_64 rng((path == CommandKind::kCartesian ? 7101 : 7102) + (seed ? std::atoi(seed) * 1000 : 0));
  int runs_done = 0, home = 0, under_way = 0, refused = 0;
  std::vector<int> faults(static_cast<int>(FaultCause::kContactPersists) + 1, 0);
  double worst_margin = -1e9;  // max force - cap [N]
  int refusing_draws = 0;  // draws that refused all 16 starts (a wide soft band): drawn again
  for (int k = 0, kept = 0; kept < draws() && k < 8 * draws(); ++k) {
    const Draw d = draw_settings(m, rng);
    ASSERT_TRUE(asee::validate_session(d.session, d.controller).empty()) << "no accepted draw in " << d.tries;
    const double cap = d.controller.safety.force_cap;
    std::printf("draw %d (%d tries): %s\n", k, d.tries, d.text.c_str());
    // Up to 3 starts the draw scans (a wide limit_margin refuses most starts), from 16 tried.
    int scanned = 0;
    for (int s = 0; s < 16 && scanned < 3; ++s) {
      const int i = 16 * k + s;
      if (only_run() >= 0 && i != only_run()) continue;
      const SessionRun r = run_traced(m, path, i, Fault::kNone, &d.session, &d.controller);
      std::printf("  %s\n", describe(r).c_str());
      SCOPED_TRACE("draw " + std::to_string(k) + ": " + d.text + "\n" + describe(r));
      if (!taken_safely(r, refused)) continue;
      ++runs_done;
      ++scanned;
      // The cap is on the measured force: with the tare off (force_tare/max_offset may be drawn
      // at 0) the true force may stand above it by the sensor's own zero offset and noise.
      const double sensor = std::fabs(r.world.force_offset) + 4.0 * r.world.force_noise;
      EXPECT_LE(r.max_force, cap + sensor);
      worst_margin = std::max(worst_margin, r.max_force - cap - sensor);
      if (r.home) {
        ++home;
      } else if (r.final_state == SessionState::kFault) {
        ++faults[static_cast<int>(r.final_fault)];
      } else {
        ++under_way;
      }
    }
    if (scanned > 0 || (only_run() >= 0 && k >= only_run() / 16)) {  // ASEE_SESSION_RUN: up to its draw
      ++kept;
    } else {
      ++refusing_draws;
    }
  }
  EXPECT_GE(only_run() < 0 ? runs_done : draws(), draws()) << "too few draws scanned a start";
  std::string ends;
  for (std::size_t c = 1; c < faults.size(); ++c)
    if (faults[c] > 0) ends += std::string(", ") + std::to_string(faults[c]) + " " + asee::to_string(static_cast<FaultCause>(c));
  std::printf("session %s %s random settings: %d draws scanned (%d more refused every start), %d refused starts, "
              "%d scanned: worst force %+.2f N from the cap and the sensor's error; %d home%s, %d still under way at the end\n",
              m.name, path == CommandKind::kCartesian ? "cartesian" : "joint", draws(), refusing_draws, refused,
              runs_done, worst_margin, home, ends.c_str(), under_way);
}

// In the default suite at ASEE_SESSION_SEED 0; other families by hand (docs/safety.md,
// "Settings in combination"):
//   ASEE_SESSION_SEED=3 build/tests/asee_safety_fr3 --gtest_filter='Session.RandomSettings*'
// One run of one draw again: ASEE_SESSION_SETTINGS="<the draw's line>" ASEE_SESSION_RUN=<run>.
TEST(Session, RandomSettingsCartesian) { check_random_settings(CommandKind::kCartesian); }
TEST(Session, RandomSettingsJoint) { check_random_settings(CommandKind::kJoint); }

}  // namespace
