// SPDX-License-Identifier: MIT
// Safety, teleop composition and the per-cycle ProbeController: force cap, watchdogs,
// invalid inputs, and a closed loop through the Panda kinematics.
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "asee/control/probe_controller.hpp"
#include "asee/core/constants.hpp"
#include "control/test_util.hpp"

namespace {

using asee::Status;
using asee_test::rng_for;
using asee_test::seed_count;
using Ctrl = asee::ProbeController<double>;
using In = asee::ControlInput<double>;
using Out = asee::ControlOutput<double>;
using V7 = Eigen::Matrix<double, 7, 1>;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

V7 ready() {
  const double pi = asee::kPi<double>;
  V7 q;
  q << 0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4;
  return q;
}

// A valid, fresh input in the scanning stage with a tilted normal.
In nominal(double now = 1.0) {
  In in;
  in.normal_probe = Eigen::Vector3d(0.1, -0.05, 1.0).normalized();
  in.normal_valid = true;
  in.normal_time = now;
  in.force_z = 2.0;
  in.force_time = now;
  in.near_dz = 0.12;
  in.now = now;
  in.dt = 1.0 / 30;
  in.q = ready();
  return in;
}

bool all_zero(const Out& o) {
  return o.twist_body.norm() == 0 && o.twist_space.norm() == 0 && o.tip_twist_base.norm() == 0 && o.qdot.norm() == 0;
}

// ---- teleop ----------------------------------------------------------------------------

TEST(Teleop, DeadZoneScalingAndComposition) {
  const asee::TeleopSettings s;
  EXPECT_EQ(asee::apply_dead_zone(0.05, s.dead_zone), 0.0);
  EXPECT_EQ(asee::apply_dead_zone(-0.1, s.dead_zone), 0.0);
  EXPECT_NEAR(asee::apply_dead_zone(0.1 + 1e-12, s.dead_zone), 0.0, 1e-10);  // continuous at the edge
  EXPECT_EQ(asee::apply_dead_zone(1.0, s.dead_zone), 1.0);
  EXPECT_EQ(asee::apply_dead_zone(-3.0, s.dead_zone), -1.0);  // clamped
  EXPECT_EQ(asee::apply_dead_zone(kNaN, s.dead_zone), 0.0);
  Eigen::Vector3d j;
  ASSERT_EQ(asee::joystick_to_velocity<double>({1.0, -1.0, 0.55}, s, j), Status::kOk);
  EXPECT_NEAR(j(0), s.max_slide_speed, 1e-15);
  EXPECT_NEAR(j(1), -s.max_slide_speed, 1e-15);
  EXPECT_NEAR(j(2), s.max_twist_rate * 0.5, 1e-15);
  EXPECT_EQ(asee::joystick_to_velocity<double>({kNaN, 0, 0}, s, j), Status::kNonFiniteInput);
  EXPECT_EQ(j.norm(), 0.0);
  // Eq. (7) slots: [v_tx, v_ty, v_tz, omega_nx, omega_ny, omega_nz].
  const auto t = asee::compose_body_twist<double>(Eigen::Vector3d(1, 2, 3), 4.0, Eigen::Vector2d(5, 6));
  Eigen::Matrix<double, 6, 1> want;
  want << 1, 2, 4, 5, 6, 3;
  EXPECT_EQ(t, want);
}

TEST(Safety, FreshnessAndSaturation) {
  EXPECT_TRUE(asee::is_fresh(1.0, 1.05, 0.1));
  EXPECT_FALSE(asee::is_fresh(1.0, 1.2, 0.1));
  EXPECT_FALSE(asee::is_fresh(1.3, 1.2, 0.1));  // from the future
  EXPECT_FALSE(asee::is_fresh(kNaN, 1.2, 0.1));
  Eigen::Matrix<double, 6, 1> t;
  t << 0.3, 0.4, 0, 2, 0, 0;
  asee::SafetySettings s;
  EXPECT_TRUE(asee::limit_twist(t, s));
  EXPECT_NEAR(t.head<3>().norm(), s.max_linear_speed, 1e-15);
  EXPECT_NEAR(t(0) / t(1), 0.75, 1e-12);  // direction kept
  EXPECT_NEAR(t.tail<3>().norm(), s.max_angular_speed, 1e-15);
}

// ---- ProbeController -------------------------------------------------------------------

TEST(ProbeController, NominalCycleComposesTheLaws) {
  Ctrl c;
  In in = nominal();
  in.joystick = {0.5, 0.0, 0.0};
  Out o;
  ASSERT_EQ(c.update(in, o), Status::kOk);
  EXPECT_EQ(o.stage, asee::ContactStage::kScanning);
  EXPECT_GT(o.twist_body(0), 0.0);  // joystick x slide
  EXPECT_GT(o.twist_body(2), 0.0);  // 2 N < 3.5 N: press in along +z
  EXPECT_GT(o.twist_body(4), 0.0);  // n_x > 0: omega_y > 0
  EXPECT_GT(o.twist_body(3), 0.0);  // n_y < 0: omega_x > 0
  EXPECT_EQ(o.twist_body(5), 0.0);
  // Eq. (6) and eq. (5) consistency.
  EXPECT_LT((o.twist_space - asee::body_to_space(o.base_T_probe, o.twist_body)).norm(), 1e-15);
  Eigen::Matrix<double, 6, 7> J;
  Eigen::Isometry3d T;
  c.kinematics().jacobian(in.q, J, T);
  EXPECT_LT((J * o.qdot - o.tip_twist_base).norm(), 1e-9);
  EXPECT_FALSE(o.flags.watchdog || o.flags.force_stale || o.flags.force_cap || o.flags.invalid_input);
}

TEST(ProbeController, ForceCapRetractsAndPausesOrientation) {
  Ctrl c;
  In in = nominal();
  in.force_z = 12.0;  // above the 10 N cap
  in.joystick = {1.0, 1.0, 1.0};
  Out o;
  EXPECT_EQ(c.update(in, o), Status::kForceCapExceeded);
  EXPECT_TRUE(o.flags.force_cap);
  EXPECT_NEAR(o.twist_body(2), -c.settings().safety.retract_speed, 1e-15);  // along -z
  EXPECT_EQ(o.twist_body.tail<3>().norm(), 0.0);                           // orientation paused
  EXPECT_EQ(o.twist_body.head<2>().norm(), 0.0);                           // no slide either
  // In the base frame, the tip moves along -probe z.
  const Eigen::Vector3d z = o.base_T_probe.linear().col(2);
  EXPECT_LT((o.tip_twist_base.head<3>() + c.settings().safety.retract_speed * z).norm(), 1e-15);
  // A configurable cap.
  auto s = c.settings();
  s.safety.force_cap = 15.0;
  Ctrl c2(s);
  EXPECT_NE(c2.update(in, o), Status::kForceCapExceeded);
  EXPECT_GT(o.twist_body.tail<3>().norm(), 0.0);
}

TEST(ProbeController, WatchdogHoldsOrientation) {
  Ctrl c;
  Out o;
  In in = nominal(1.0);
  ASSERT_EQ(c.update(in, o), Status::kOk);
  EXPECT_GT(o.twist_body.segment<2>(3).norm(), 0.0);
  // Normals stop arriving; the force keeps coming.
  for (int k = 1; k <= 12; ++k) {
    in.now = 1.0 + k / 30.0;
    in.force_time = in.now;
    in.normal_valid = false;
    const Status st = c.update(in, o);
    if (in.now - 1.0 > c.settings().safety.normal_timeout + 1e-9) {
      EXPECT_EQ(st, Status::kWatchdogTimeout) << "k=" << k;
      EXPECT_TRUE(o.flags.watchdog);
      EXPECT_EQ(o.twist_body(3), 0.0);
      EXPECT_EQ(o.twist_body(4), 0.0);
      EXPECT_GT(o.twist_body(2), 0.0);  // force law still runs
    } else {
      EXPECT_EQ(st, Status::kOk) << "k=" << k;
    }
  }
  // A normal with an old timestamp does not feed the watchdog.
  in.normal_valid = true;
  in.normal_time = 1.0;
  EXPECT_EQ(c.update(in, o), Status::kWatchdogTimeout);
  // A fresh one resumes orientation control.
  in.normal_time = in.now;
  EXPECT_EQ(c.update(in, o), Status::kOk);
  EXPECT_GT(o.twist_body.segment<2>(3).norm(), 0.0);
}

// A host clock that jumps forward for a few cycles and steps back: the normals stamped on the
// jumped clock must not lock out every later normal until the clock catches up again.
// The tilt of eq. (2) slows linearly from sigma_slow and holds from sigma_hold: at the midpoint
// it keeps half the rate (the first cycle, so the derivative memory is the same in both), at
// sigma_hold none, with status kUncertain; the force and teleop parts go on unchanged.
TEST(ProbeController, TheNormalsUncertaintySlowsThenHoldsTheTilt) {
  const asee::OrientationLawSettings os;
  auto cycle = [](double sigma, Out& o) {
    Ctrl c;
    In in = nominal();
    in.normal_sigma = sigma;
    return c.update(in, o);
  };
  Out sure, half, held, nan_sigma;
  ASSERT_EQ(cycle(0.0, sure), Status::kOk);
  EXPECT_FALSE(sure.flags.uncertain);
  ASSERT_EQ(cycle(os.sigma_slow, sure), Status::kOk);  // at sigma_slow: not slowed yet
  EXPECT_FALSE(sure.flags.uncertain);
  ASSERT_EQ(cycle(0.5 * (os.sigma_slow + os.sigma_hold), half), Status::kOk);
  EXPECT_TRUE(half.flags.uncertain);
  EXPECT_FALSE(half.flags.uncertain_hold);
  EXPECT_NEAR(half.twist_body(3), 0.5 * sure.twist_body(3), 1e-12);
  EXPECT_NEAR(half.twist_body(4), 0.5 * sure.twist_body(4), 1e-12);
  EXPECT_EQ(half.twist_body(2), sure.twist_body(2));  // the force law is not slowed
  EXPECT_EQ(cycle(os.sigma_hold, held), Status::kUncertain);
  EXPECT_TRUE(held.flags.uncertain_hold);
  EXPECT_EQ(held.twist_body(3), 0.0);
  EXPECT_EQ(held.twist_body(4), 0.0);
  EXPECT_EQ(held.twist_body(2), sure.twist_body(2));
  EXPECT_EQ(cycle(kNaN, nan_sigma), Status::kUncertain);  // an unknown uncertainty holds too
  EXPECT_EQ(nan_sigma.twist_body(3), 0.0);
  EXPECT_TRUE(nan_sigma.twist_body.allFinite());
}

TEST(ProbeController, WatchdogRecoversAfterTheClockStepsBack) {
  Ctrl c;
  Out o;
  for (int k = 0; k < 10; ++k) EXPECT_EQ(c.update(nominal(1.0 + k / 30.0), o), Status::kOk);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(c.update(nominal(6.0 + k / 30.0), o), Status::kOk);  // +5 s jump
  // Back on the true clock: the first cycle has no fresh normal in its past ...
  In in = nominal(1.0 + 13 / 30.0);
  in.normal_valid = false;
  EXPECT_EQ(c.update(in, o), Status::kWatchdogTimeout);
  // ... and the next valid normal is used again at once, not 5 s later.
  EXPECT_EQ(c.update(nominal(1.0 + 14 / 30.0), o), Status::kOk);
  EXPECT_FALSE(o.flags.watchdog);
  EXPECT_GT(o.twist_body.segment<2>(3).norm(), 0.0);
}

TEST(ProbeController, StaleForceStopsZ) {
  Ctrl c;
  Out o;
  In in = nominal(2.0);
  in.force_time = 2.0 - 0.5;  // older than the 0.1 s timeout
  EXPECT_EQ(c.update(in, o), Status::kForceStale);
  EXPECT_TRUE(o.flags.force_stale);
  EXPECT_EQ(o.twist_body(2), 0.0);
  EXPECT_GT(o.twist_body.segment<2>(3).norm(), 0.0);  // orientation continues
  in.force_time = 2.0;
  in.force_z = kNaN;
  EXPECT_EQ(c.update(in, o), Status::kForceStale);
  EXPECT_EQ(o.twist_body(2), 0.0);
}

TEST(ProbeController, InvalidInputNeverMoves) {
  Out o;
  {
    for (int field = 0; field < 4; ++field) {
      Ctrl c;
      In in = nominal();
      if (field == 0) in.now = kNaN;
      if (field == 1) in.dt = 0.0;
      if (field == 2) in.dt = -1.0;
      if (field == 3) in.q(3) = std::numeric_limits<double>::infinity();
      EXPECT_NE(c.update(in, o), Status::kOk) << "field " << field;
      EXPECT_TRUE(all_zero(o)) << "field " << field;
      EXPECT_TRUE(o.flags.invalid_input);
    }
  }
  {  // NaN normal on a fresh controller: no rotation
    Ctrl c;
    In in = nominal();
    in.normal_probe = Eigen::Vector3d(kNaN, 0, 1);
    c.update(in, o);
    EXPECT_EQ(o.twist_body.segment<2>(3).norm(), 0.0);
  }
  {  // NaN joystick: no slide, no twist
    Ctrl c;
    In in = nominal();
    in.joystick = {kNaN, 1.0, 1.0};
    EXPECT_EQ(c.update(in, o), Status::kNonFiniteInput);
    EXPECT_EQ(o.twist_body(0), 0.0);
    EXPECT_EQ(o.twist_body(1), 0.0);
    EXPECT_EQ(o.twist_body(5), 0.0);
  }
  {  // landing without a distance: no z motion
    Ctrl c;
    In in = nominal();
    in.near_dz = kNaN;
    in.force_z = 0.0;  // not touching
    EXPECT_EQ(c.update(in, o), Status::kNonFiniteInput);
    EXPECT_EQ(o.stage, asee::ContactStage::kLanding);
    EXPECT_EQ(o.twist_body(2), 0.0);
  }
  // Fuzz: random mixtures of NaN, Inf and huge values. Outputs stay finite and in the limits.
  const int n = seed_count(2000);
  Ctrl c;
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(30, i);
    std::uniform_int_distribution<int> pick(0, 5);
    std::normal_distribution<double> g(0, 1);
    auto val = [&](double nominal_value) {
      switch (pick(rng)) {
        case 0: return kNaN;
        case 1: return std::numeric_limits<double>::infinity() * (g(rng) > 0 ? 1 : -1);
        case 2: return 1e30 * g(rng);
        default: return nominal_value + 0.1 * g(rng);
      }
    };
    In in = nominal(1.0 + i / 30.0);
    in.normal_probe = Eigen::Vector3d(val(0.1), val(0.0), val(1.0));
    in.normal_time = val(in.now);
    in.force_z = val(3.5);
    in.force_time = val(in.now);
    in.near_dz = val(0.12);
    in.joystick = {val(0.0), val(0.0), val(0.0)};
    in.dt = val(1.0 / 30);
    for (int j = 0; j < 7; ++j) in.q(j) = pick(rng) == 0 ? val(in.q(j)) : in.q(j);
    const Status st = c.update(in, o);
    ASSERT_TRUE(o.twist_body.allFinite() && o.twist_space.allFinite() && o.qdot.allFinite()) << "case " << i;
    EXPECT_LE(o.twist_body.head<3>().norm(), c.settings().safety.max_linear_speed * (1 + 1e-12)) << "case " << i;
    EXPECT_LE(o.twist_body.tail<3>().norm(), c.settings().safety.max_angular_speed * (1 + 1e-12)) << "case " << i;
    if (!std::isfinite(in.now) || !std::isfinite(in.dt) || !(in.dt > 0) || !in.q.allFinite()) {
      EXPECT_TRUE(all_zero(o)) << "case " << i << " status " << asee::to_string(st);
    }
    if (!std::isfinite(in.force_z) || !std::isfinite(in.force_time)) {
      EXPECT_EQ(o.twist_body(2), 0.0) << "case " << i;
    }
    if (!(std::isfinite(in.joystick.x) && std::isfinite(in.joystick.y) && std::isfinite(in.joystick.twist))) {
      EXPECT_EQ(o.twist_body(0), 0.0) << "case " << i;
      EXPECT_EQ(o.twist_body(5), 0.0) << "case " << i;
    }
  }
}

TEST(ProbeController, TeleopOnlyWhenScanning) {
  Ctrl c;
  In in = nominal();
  in.near_dz = 0.3;  // landing
  in.force_z = 0.0;
  in.joystick = {1.0, 1.0, 1.0};
  Out o;
  ASSERT_EQ(c.update(in, o), Status::kOk);
  EXPECT_EQ(o.stage, asee::ContactStage::kLanding);
  EXPECT_EQ(o.twist_body(0), 0.0);
  EXPECT_EQ(o.twist_body(5), 0.0);
  EXPECT_GT(o.twist_body(2), 0.0);  // approaching
}

TEST(ProbeController, NearSingularIsFlaggedAndBounded) {
  Ctrl c;
  In in = nominal();
  in.q = V7::Zero();  // singular (and outside joint 4's range; kinematics only)
  Out o;
  EXPECT_EQ(c.update(in, o), Status::kNearSingular);
  EXPECT_TRUE(o.flags.near_singular);
  EXPECT_TRUE(o.qdot.allFinite());
  for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(o.qdot(i)), asee::panda_model().qdot_max[i] * (1 + 1e-12));
}

// Closed loop through everything: moving average (W = 7), eq. (2), eq. (6), eq. (5) and the
// Panda kinematics. The skin is a plane whose into-body normal is fixed in the base frame;
// each 30 Hz cycle q += q_dot dt. Force and distance are held at the reference (scanning),
// so only the orientation moves. The probe z must end on the normal within 0.1 deg.
TEST(ProbeController, ClosedLoopAlignsTheProbeThroughTheRobot) {
  const int n = seed_count(20);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(31, i);
    std::normal_distribution<double> g(0, 1);
    std::uniform_real_distribution<double> ang(5.0, 30.0);
    Ctrl c;
    In in = nominal(0.0);
    Eigen::Isometry3d T;
    c.kinematics().forward(in.q, T);
    Eigen::Vector3d axis(g(rng), g(rng), 0);
    axis = T.linear() * axis.normalized();  // tilt about an axis normal to probe z
    const double tilt = ang(rng) * asee::kRadPerDeg<double>;
    const Eigen::Vector3d n_base = Eigen::AngleAxisd(tilt, axis) * T.linear().col(2);
    double err_deg = 0;
    for (int k = 0; k < 30 * 20; ++k) {
      in.now = k / 30.0;
      c.kinematics().forward(in.q, T);
      in.normal_probe = T.linear().transpose() * n_base;
      in.normal_time = in.now;
      in.force_z = c.settings().force.force_ref;
      in.force_time = in.now;
      Out o;
      const Status st = c.update(in, o);
      // kJointLimit only as a braking curve slowing it (a joint nearing its limit), never a stop.
      ASSERT_TRUE(st == Status::kOk || st == Status::kNearSingular || (st == Status::kJointLimit && !o.flags.joint_limit))
          << asee::to_string(st);
      in.q += o.qdot * in.dt;
      c.kinematics().forward(in.q, T);
      err_deg = std::acos(std::min(1.0, T.linear().col(2).dot(n_base))) * asee::kDegPerRad<double>;
    }
    EXPECT_LT(err_deg, 0.1) << "case " << i << " tilt_deg=" << tilt * asee::kDegPerRad<double>
                            << " axis=" << axis.transpose();
  }
}

}  // namespace
