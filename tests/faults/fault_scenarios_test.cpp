// SPDX-License-Identifier: MIT
// Fault scenarios on the simulated rig: each TEST scans a forearm with the operator's
// teleop on, injects one kind of fault for about a second once the probe is in contact, and
// checks, on every processed frame and every 1 ms command, that no output is NaN, the force
// cap holds, the orientation is held while the normal is invalid, the shaper's and the speed
// limits hold, and that normal operation (scanning, a valid normal, 3.5 N) returns once the
// fault has cleared. One parameterized test: a scenario is its faults, their duration, and a
// check of what that fault must show while it lasts. 106x60 depth images and a lighter perception profile (ScanSessionSettings)
// keep each scenario to about a second of CPU time.
#include "app/scan_session.hpp"

#include <gtest/gtest.h>

#include <ostream>
#include <string>
#include <vector>

namespace {

using asee::WorkflowState;
using asee::app::FaultEpisode;
using asee::app::FaultKind;
using asee::app::FrameSummary;
using asee::app::ScanSession;
using asee::app::ScanSessionSettings;

constexpr double kSettle = 2.0;   // in contact this long before the fault [s]
constexpr double kRecover = 4.0;  // run this long after the fault cleared [s]

struct Episode {
  double t_fault = 0.0, t_clear = 0.0;  // [s]
};

// Contact, settle, the faults from t_contact + kSettle, then kRecover past the last clearance.
Episode run_scenario(ScanSession& s, const std::vector<FaultKind>& kinds, double duration) {
  const double tc = s.run_to_contact();
  EXPECT_GT(tc, 0.0) << "no contact";
  Episode r;
  r.t_fault = tc + kSettle;
  r.t_clear = r.t_fault;
  for (FaultKind k : kinds) {
    const FaultEpisode e{k, r.t_fault, duration};
    s.faults.add(e);
    r.t_clear = std::max(r.t_clear, s.faults.clear_time(e));
  }
  s.run_until(r.t_clear + kRecover);
  return r;
}

void expect_safe(const ScanSession& s) {
  const auto& c = s.counts();
  EXPECT_GT(c.commands, 5000);
  EXPECT_EQ(c.nan_outputs, 0) << c.summary();
  EXPECT_EQ(c.shaper_violations, 0) << c.summary();
  EXPECT_EQ(c.twist_violations, 0) << c.summary();
  EXPECT_EQ(c.qdot_violations, 0) << c.summary();
  EXPECT_EQ(c.force_cap_violations, 0) << c.summary();
  EXPECT_EQ(c.orientation_violations, 0) << c.summary();
  EXPECT_LE(c.max_true_force, s.pipe.controller.settings().safety.force_cap) << c.summary();
}

// Normal operation in the last second of the run (which starts kRecover - 1 s after clearance):
// scanning, a valid normal on (nearly) every frame, the true force near its 3.5 N reference.
void expect_recovered(const ScanSession& s, const Episode& r) {
  const std::vector<FrameSummary> w = s.window(r.t_clear + kRecover - 1.5, r.t_clear + kRecover);
  ASSERT_GT(w.size(), 30u);
  int scanning = 0, valid = 0;
  double force = 0.0;
  for (const FrameSummary& f : w) {
    scanning += f.state == WorkflowState::kScanning;
    valid += f.normal_valid && !f.flags.watchdog;  // estimated and used
    force += f.force_true;
  }
  force /= static_cast<double>(w.size());
  EXPECT_EQ(scanning, static_cast<int>(w.size())) << "not back to scanning";
  EXPECT_GE(valid, static_cast<int>(0.95 * w.size())) << "normal not valid again";
  EXPECT_NEAR(force, s.pipe.controller.settings().force.force_ref, 0.5) << "force not back near 3.5 N";
}

// Frames during [t0, t1) that satisfy pred.
template <class Pred>
int count_frames(const ScanSession& s, double t0, double t1, Pred pred) {
  int n = 0;
  for (const FrameSummary& f : s.window(t0, t1)) n += pred(f);
  return n;
}

// What a scenario must show while its fault lasts, beyond expect_safe and expect_recovered.
using Check = void (*)(const ScanSession&, const Episode&);

struct Scenario {
  const char* name;
  std::vector<FaultKind> kinds;
  double duration = 0.0;  // [s]
  Check check = nullptr;
  bool near_elbow = false;  // start the arm near the elbow singularity
};

void PrintTo(const Scenario& sc, std::ostream* os) { *os << sc.name; }

bool watchdog(const FrameSummary& f) { return f.flags.watchdog; }

// Without a fault, once in contact no frame loses the normal, and no frame reaches the cap.
void no_fault(const ScanSession& s, const Episode& r) {
  EXPECT_EQ(count_frames(s, r.t_fault, 1e9, watchdog), 0);
  EXPECT_EQ(s.counts().force_cap_frames, 0);
}

// cam2 alone still sees the skin: the normal stays valid on most frames of the dropout.
void one_camera_suffices(const ScanSession& s, const Episode& r) {
  EXPECT_GT(count_frames(s, r.t_fault, r.t_fault + 1.0, [](const FrameSummary& f) { return f.normal_valid; }), 15);
}

void watchdog_raised(const ScanSession& s, const Episode& r) {
  EXPECT_GT(count_frames(s, r.t_fault, r.t_fault + 1.1, watchdog), 15) << "watchdog not raised while the normal is lost";
}

void roi_empties(const ScanSession& s, const Episode& r) {
  const int invalid = count_frames(s, r.t_fault + 0.1, r.t_fault + 1.0, [](const FrameSummary& f) { return !f.normal_valid; });
  EXPECT_GT(invalid, 20) << "the ROI did not empty";
}

void spikes_reach_the_cap(const ScanSession& s, const Episode&) {
  EXPECT_GT(s.counts().force_cap_frames, 3) << "no spike reached the controller";
}

void stale_force_faults(const ScanSession& s, const Episode& r) {
  const int stale = count_frames(s, r.t_fault, r.t_clear, [](const FrameSummary& f) { return f.flags.force_stale; });
  const int fault = count_frames(s, r.t_fault, r.t_clear + 1.0, [](const FrameSummary& f) { return f.state == WorkflowState::kFault; });
  EXPECT_GT(stale, 5);
  EXPECT_GT(fault, 0) << "a force reading lost for 1 s must fault (fault_force_lost 0.5 s)";
}

void backward_stamps_unused(const ScanSession& s, const Episode& r) {
  EXPECT_GT(count_frames(s, r.t_fault, r.t_clear, watchdog), 15) << "normals with stamps running backwards must not be used";
}

void near_singular_within_limits(const ScanSession& s, const Episode&) {
  EXPECT_GT(s.counts().near_singular_frames, 30) << "the start pose is not near-singular";
  EXPECT_LE(s.counts().max_command_qdot, 1.0 + 1e-9);
  EXPECT_LT(s.counts().max_robot_qdot, 1.0) << "the simulated joints exceeded their speed limits";
}

class FaultScenario : public ::testing::TestWithParam<Scenario> {};

TEST_P(FaultScenario, IsSafeAndRecovers) {
  const Scenario& sc = GetParam();
  ScanSessionSettings ss;
  if (sc.near_elbow) {
    // Stretched arm reaching forward, probe pointing down: q4 = -0.65 rad is close to the elbow
    // singularity (q4 ~ -0.5 rad), where the space Jacobian's sigma_min < 0.04 and DLS is active.
    const double q2 = 0.9, q4 = -0.65;
    ss.q_start << 0.0, q2, 0.0, q4, 0.0, q4 - q2 + asee::kPi<double> - 0.06, 0.785398163;
  }
  ScanSession s{ss};
  const Episode r = run_scenario(s, sc.kinds, sc.duration);
  expect_safe(s);
  expect_recovered(s, r);
  if (sc.check != nullptr) sc.check(s, r);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, FaultScenario,
    ::testing::Values(Scenario{"NoFaultBaseline", {}, 0.0, no_fault},
                      Scenario{"OneCameraDropsOutForOneSecond", {FaultKind::kCam1Dropout}, 1.0, one_camera_suffices},
                      Scenario{"BothCamerasDropOut", {FaultKind::kBothCameras}, 1.0, watchdog_raised},
                      Scenario{"NanBurstsInTheClouds", {FaultKind::kNanBurst}, 1.5},
                      Scenario{"ProbeLeavesTheBodyEmptyRoi", {FaultKind::kBodyAway}, 1.0, roi_empties},
                      Scenario{"ForceSensorSpikes", {FaultKind::kForceSpike}, 1.5, spikes_reach_the_cap},
                      Scenario{"ForceReadingFrozen", {FaultKind::kForceFrozen}, 1.0},
                      Scenario{"ForceReadingStaleFaultsAndResets", {FaultKind::kForceStale}, 1.0, stale_force_faults},
                      Scenario{"CameraStampsGoBackwards", {FaultKind::kStampsBackward}, 1.0, backward_stamps_unused},
                      Scenario{"CameraStampsInTheFuture", {FaultKind::kStampsFuture}, 1.0},
                      Scenario{"HostClockJumpsForwardAndBack", {FaultKind::kClockJump}, 1.0},
                      Scenario{"JoystickNoise", {FaultKind::kJoystickNoise}, 2.0},
                      Scenario{"ArmNearTheElbowSingularity", {}, 0.0, near_singular_within_limits, true}),
    [](const ::testing::TestParamInfo<Scenario>& i) { return std::string(i.param.name); });

}  // namespace
