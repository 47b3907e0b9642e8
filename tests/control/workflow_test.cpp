// SPDX-License-Identifier: MIT
// The workflow of Fig. 3 on its own: every transition and every FaultCause, against a scripted
// controller (status, stage and force flag chosen per cycle), and one landing with the real
// ProbeController.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "asee/robot/serial_kinematics.hpp"
#include "asee/control/probe_controller.hpp"
#include "asee/core/constants.hpp"
#include "asee/pipeline/workflow.hpp"

namespace {

using asee::ContactStage;
using asee::FaultCause;
using asee::Status;
using asee::WorkflowState;
using V7 = Eigen::Matrix<double, 7, 1>;

// A controller whose next update() returns what the test says; counts resets.
struct ScriptedController {
  Status status = Status::kOk;
  ContactStage stage = ContactStage::kLanding;
  bool force_stale = false;
  int resets = 0;
  asee::SerialKinematics<double> kin{asee::franka_kinematics()};

  Status update(const asee::ControlInput<double>&, asee::ControlOutput<double>& out) {
    out = asee::ControlOutput<double>();
    out.stage = stage;
    out.flags.force_stale = force_stale;
    out.tip_twist_base << 0.01, 0, 0, 0, 0, 0;  // a moving command, to see when it is passed on
    out.qdot << 0.1, 0, 0, 0, 0, 0, 0;
    return status;
  }
  void reset() { ++resets; }
  const asee::SerialKinematics<double>& kinematics() const { return kin; }
};

using Flow = asee::Workflow<ScriptedController>;

V7 workflow_home() { return asee::WorkflowSettings().q_home; }

asee::ControlInput<double> cycle(double now, const V7& q = workflow_home()) {
  asee::ControlInput<double> in;
  in.now = now;
  in.dt = 1.0 / 30;
  in.q = q;
  return in;
}

asee::WorkflowRequest request(bool start, bool finish, bool reset_fault) {
  asee::WorkflowRequest r;
  r.start = start;
  r.finish = finish;
  r.reset_fault = reset_fault;
  return r;
}

bool commands_zero(const asee::WorkflowOutput& o) { return o.tip_twist_base.norm() == 0 && o.qdot.norm() == 0; }

TEST(Workflow, HomeWaitsForStartThenLandsThenScans) {
  ScriptedController c;
  Flow w;
  asee::WorkflowOutput o;
  w.step(c, cycle(0.0), {}, o);
  EXPECT_EQ(o.state, WorkflowState::kHome);
  EXPECT_TRUE(commands_zero(o)) << "home commands no motion";
  w.step(c, cycle(0.1), request(true, false, false), o);
  EXPECT_EQ(o.state, WorkflowState::kLanding);
  EXPECT_EQ(c.resets, 1) << "start resets the controller";
  EXPECT_FALSE(commands_zero(o)) << "landing passes the controller's command on";
  EXPECT_EQ(o.tip_twist_base, o.control.tip_twist_base);
  EXPECT_EQ(o.qdot, o.control.qdot);
  c.stage = ContactStage::kScanning;
  w.step(c, cycle(0.2), {}, o);
  EXPECT_EQ(o.state, WorkflowState::kScanning) << "the force law's contact ends landing";
  w.step(c, cycle(0.3), request(true, false, false), o);
  EXPECT_EQ(o.state, WorkflowState::kScanning) << "start means nothing while scanning";
}

TEST(Workflow, FinishReturnsHomeAtTheBoundedSpeedAndStopsThere) {
  ScriptedController c;
  Flow w;
  asee::WorkflowOutput o;
  w.step(c, cycle(0.0), request(true, false, false), o);
  c.stage = ContactStage::kScanning;
  w.step(c, cycle(0.1), {}, o);
  ASSERT_EQ(o.state, WorkflowState::kScanning);
  V7 q = workflow_home();
  q(1) += 0.4;
  q(3) -= 0.2;
  w.step(c, cycle(0.2, q), request(false, true, false), o);
  EXPECT_EQ(o.state, WorkflowState::kReturning);
  // qdot = gain (q_home - q), its largest component capped at return_max_qdot, direction kept.
  const V7 e = workflow_home() - q;
  EXPECT_NEAR(o.qdot.cwiseAbs().maxCoeff(), w.settings.return_max_qdot, 1e-12);
  EXPECT_NEAR(o.qdot.normalized().dot(e.normalized()), 1.0, 1e-12);
  Eigen::Matrix<double, 6, 7> J;
  Eigen::Isometry3d T;
  c.kin.jacobian(q, J, T);
  EXPECT_LT((o.tip_twist_base - J * o.qdot).norm(), 1e-12) << "the same motion at the tip";
  // Integrate the command: home within tolerance, then kHome with a controller reset.
  const int resets = c.resets;
  double now = 0.2;
  for (int i = 0; i < 2000 && o.state == WorkflowState::kReturning; ++i) {
    q += o.qdot * 0.01;
    now += 0.01;
    w.step(c, cycle(now, q), {}, o);
  }
  EXPECT_EQ(o.state, WorkflowState::kHome);
  EXPECT_LE((workflow_home() - q).cwiseAbs().maxCoeff(), w.settings.home_tolerance);
  EXPECT_EQ(c.resets, resets + 1);
  EXPECT_TRUE(commands_zero(o));
}

TEST(Workflow, FinishWhileLandingReturnsToo) {
  ScriptedController c;
  Flow w;
  asee::WorkflowOutput o;
  w.step(c, cycle(0.0), request(true, false, false), o);
  V7 q = workflow_home();
  q(0) += 0.1;
  w.step(c, cycle(0.1, q), request(false, true, false), o);
  EXPECT_EQ(o.state, WorkflowState::kReturning);
  EXPECT_FALSE(commands_zero(o));
}

TEST(Workflow, EveryFaultCauseGivesZeroCommandsUntilReset) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (FaultCause cause : {FaultCause::kInvalidRobotState, FaultCause::kKinematics, FaultCause::kForceLost}) {
    SCOPED_TRACE(asee::to_string(cause));
    ScriptedController c;
    Flow w;
    asee::WorkflowOutput o;
    w.step(c, cycle(0.0), request(true, false, false), o);
    c.stage = ContactStage::kScanning;
    w.step(c, cycle(0.1), {}, o);
    ASSERT_EQ(o.state, WorkflowState::kScanning);
    double now = 0.1;
    if (cause == FaultCause::kInvalidRobotState) {
      V7 q = workflow_home();
      q(2) = nan;
      w.step(c, cycle(now += 0.1, q), {}, o);
    } else if (cause == FaultCause::kKinematics) {
      c.status = Status::kDegenerate;
      w.step(c, cycle(now += 0.1), {}, o);
    } else {
      c.force_stale = true;  // stale for fault_force_lost (0.5 s) while scanning
      for (int i = 0; i < 5; ++i) {
        w.step(c, cycle(now += 0.1), {}, o);
        EXPECT_EQ(o.state, WorkflowState::kScanning) << "not yet: " << i;
      }
      w.step(c, cycle(now += 0.11), {}, o);
    }
    EXPECT_EQ(o.state, WorkflowState::kFault);
    EXPECT_EQ(o.fault, cause);
    EXPECT_TRUE(commands_zero(o)) << "a fault commands nothing";
    c.status = Status::kOk;
    c.force_stale = false;
    w.step(c, cycle(now += 0.1), request(true, true, false), o);
    EXPECT_EQ(o.state, WorkflowState::kFault) << "start and finish do not leave a fault";
    EXPECT_TRUE(commands_zero(o));
    V7 bad = workflow_home();
    bad(0) = nan;
    w.step(c, cycle(now += 0.1, bad), request(false, false, true), o);
    EXPECT_EQ(o.state, WorkflowState::kFault) << "reset needs finite joints";
    w.step(c, cycle(now += 0.1), request(false, false, true), o);
    EXPECT_EQ(o.state, WorkflowState::kHome);
    EXPECT_EQ(o.fault, FaultCause::kNone);
  }
}

// A fault the caller detects (the ROS node's stale joint_states): taken while moving, not at home.
TEST(Workflow, ARaisedFaultStopsAMotionAndNotAnIdleArm) {
  ScriptedController c;
  Flow w;
  asee::WorkflowOutput o;
  w.raise_fault(c, FaultCause::kRobotStateStale);
  w.step(c, cycle(0.0), {}, o);
  EXPECT_EQ(o.state, WorkflowState::kHome);
  w.step(c, cycle(0.1), request(true, false, false), o);
  ASSERT_EQ(o.state, WorkflowState::kLanding);
  w.raise_fault(c, FaultCause::kRobotStateStale);
  w.step(c, cycle(0.2), {}, o);
  EXPECT_EQ(o.state, WorkflowState::kFault);
  EXPECT_EQ(o.fault, FaultCause::kRobotStateStale);
  EXPECT_TRUE(commands_zero(o));
  w.step(c, cycle(0.3), request(false, false, true), o);
  EXPECT_EQ(o.state, WorkflowState::kHome);
}

TEST(Workflow, StaleForceWhileLandingIsNoFaultAndFreshForceClearsTheClock) {
  ScriptedController c;
  Flow w;
  asee::WorkflowOutput o;
  w.step(c, cycle(0.0), request(true, false, false), o);
  c.force_stale = true;
  double now = 0.0;
  for (int i = 0; i < 30; ++i) w.step(c, cycle(now += 0.1), {}, o);
  EXPECT_EQ(o.state, WorkflowState::kLanding) << "no contact yet: landing does not need the force";
  c.stage = ContactStage::kScanning;
  c.force_stale = false;
  w.step(c, cycle(now += 0.1), {}, o);
  c.force_stale = true;
  for (int i = 0; i < 4; ++i) w.step(c, cycle(now += 0.1), {}, o);
  c.force_stale = false;  // fresh again: the 0.5 s start over
  w.step(c, cycle(now += 0.1), {}, o);
  c.force_stale = true;
  for (int i = 0; i < 4; ++i) w.step(c, cycle(now += 0.1), {}, o);
  EXPECT_EQ(o.state, WorkflowState::kScanning);
}

TEST(Workflow, InvalidJointsWhileReturningFault) {
  ScriptedController c;
  Flow w;
  asee::WorkflowOutput o;
  w.step(c, cycle(0.0), request(true, false, false), o);
  V7 q = workflow_home();
  q(0) += 0.2;
  w.step(c, cycle(0.1, q), request(false, true, false), o);
  ASSERT_EQ(o.state, WorkflowState::kReturning);
  q(4) = std::numeric_limits<double>::infinity();
  w.step(c, cycle(0.2, q), {}, o);
  EXPECT_EQ(o.state, WorkflowState::kFault);
  EXPECT_EQ(o.fault, FaultCause::kInvalidRobotState);
  EXPECT_TRUE(commands_zero(o));
}

TEST(Workflow, LandsWithTheRealController) {
  asee::ProbeController<double> c;
  asee::Workflow<> w;
  asee::WorkflowOutput o;
  const double d = c.settings().force.d_threshold;
  auto in_at = [&](double now, double near_dz, double force) {
    asee::ControlInput<double> in = cycle(now);
    in.normal_probe = Eigen::Vector3d::UnitZ();
    in.normal_valid = true;
    in.normal_time = now;
    in.force_z = force;
    in.force_time = now;
    in.near_dz = near_dz;
    return in;
  };
  w.step(c, in_at(0.0, d + 0.05, 0.0), request(true, false, false), o);
  EXPECT_EQ(o.state, WorkflowState::kLanding);
  EXPECT_GT(o.tip_twist_base.head<3>().norm(), 0.0) << "landing moves the probe";
  double now = 0.0;
  for (int i = 0; i < 10; ++i) w.step(c, in_at(now += 1.0 / 30, d - 0.002, 2.0), {}, o);
  EXPECT_EQ(o.state, WorkflowState::kScanning);
}

}  // namespace
