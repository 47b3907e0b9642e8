// SPDX-License-Identifier: MIT
// The joint guard and the 1 kHz joint-space shaper: the robot models' bounds against their
// published formulas, the guard's scaling (direction kept, joint limits, singularities), the
// shaper's finite differences against the limits, and the written status contract of
// ProbeController, one status at a time. The robot's inverse is Eigen's complete orthogonal
// decomposition here, not the library's.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "asee/control/joint_space_shaper.hpp"
#include "asee/control/probe_controller.hpp"
#include "asee/core/asee2_rig.hpp"
#include "asee/core/constants.hpp"
#include "control/test_util.hpp"

namespace {

using asee::Status;
using asee_test::rng_for;
using asee_test::seed_count;
using V6 = Eigen::Matrix<double, 6, 1>;
using V7 = Eigen::Matrix<double, 7, 1>;

V7 ready_pose() {
  const double pi = asee::kPi<double>;
  V7 q;
  q << 0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4;
  return q;
}

/// A controller's arm setting for the shaper: the arm m, the A-SEE 2.0 probe mount, the path.
asee::ProbeControllerSettings<double> arm_setup(const asee::RobotModel& m,
                                                asee::CommandPath path = asee::CommandPath::kCartesianVelocity) {
  asee::ProbeControllerSettings<double> c;
  c.robot = m;
  c.flange_T_probe = asee::asee2::flange_T_probe<double>();
  c.path = path;
  return c;
}

Eigen::Matrix<double, 6, 7> tip_jacobian(const V7& q) {
  asee::SerialKinematics<double> kin(asee::franka_kinematics(), asee::asee2::flange_T_probe<double>());
  Eigen::Matrix<double, 6, 7> J;
  Eigen::Isometry3d T;
  kin.jacobian(q, J, T);
  return J;
}

/// The tip twist that joint j alone at unit speed makes at q [m/s; rad/s] (J e_j).
V6 joint_image(const Eigen::Matrix<double, 6, 7>& J, int j) { return J.col(j); }

// The robot's own inverse of a Cartesian command: undamped minimum norm (not the library's).
V7 robot_qdot(const V7& q, const V6& V) {
  const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
  return Eigen::CompleteOrthogonalDecomposition<Eigen::Matrix<double, 6, 7>>(J).solve(V);
}

// The robot's own inverse of the guard's twist gives back the guard's qdot, and every joint of
// it lies inside the guard's bounds.
void expect_robot_qdot_in_bounds(const asee::RobotModel& m, const asee::JointGuardSettings& s, const V7& q,
                                 const V6& Vo, const V7& qd, int c) {
  const V7 qr = robot_qdot(q, Vo);
  EXPECT_LT((qr - qd).norm(), 1e-7 * (1 + qd.norm())) << c;
  V7 lo, hi;
  asee::joint_velocity_bounds(m, s, q, lo, hi);
  for (int i = 0; i < 7; ++i) {
    EXPECT_LE(qr(i), hi(i) + 1e-9) << c << " joint " << i;
    EXPECT_GE(qr(i), lo(i) - 1e-9) << c << " joint " << i;
    EXPECT_LE(hi(i), s.velocity_fraction * m.qdot_upper(i, q(i)) + 1e-15);
  }
}

// ---- robot models: Franka's FR3 data-sheet formula, written out again -----------------------
TEST(RobotModel, Fr3VelocityBoundsFollowTheDataSheet) {
  const asee::RobotModel m = asee::fr3_model();
  for (int i = 0; i < 7; ++i) {
    for (double f : {0.0, 0.01, 0.3, 0.5, 0.7, 0.99, 1.0}) {
      const double q = m.q_min[i] + f * (m.q_max[i] - m.q_min[i]);
      const double up = std::min(m.qdot_max[i],
                                 std::max(0.0, -m.qdot_offset[i] + std::sqrt(std::max(0.0, 2 * m.qddot_dec[i] * (m.q_max[i] - q)))));
      const double lo = std::max(-m.qdot_max[i],
                                 std::min(0.0, m.qdot_offset[i] - std::sqrt(std::max(0.0, 2 * m.qddot_dec[i] * (q - m.q_min[i])))));
      EXPECT_DOUBLE_EQ(m.qdot_upper(i, q), up) << i << " " << f;
      EXPECT_DOUBLE_EQ(m.qdot_lower(i, q), lo) << i << " " << f;
    }
    EXPECT_EQ(m.qdot_upper(i, m.q_max[i]), 0.0);  // at the limit nothing more in that direction
    EXPECT_EQ(m.qdot_lower(i, m.q_min[i]), 0.0);
  }
  const asee::RobotModel p = asee::panda_model();
  EXPECT_EQ(p.qdot_upper(0, 2.8), p.qdot_max[0]);  // Panda: constant bounds
}

// ---- the guard ------------------------------------------------------------------------------
TEST(JointGuard, ScalesTheWholeTwistIntoTheBounds) {
  const int n = seed_count(200);
  for (const asee::RobotModel& m : {asee::panda_model(), asee::fr3_model()}) {
    asee::JointGuardSettings s;
    for (int c = 0; c < n; ++c) {
      auto rng = rng_for(71, c);
      std::uniform_real_distribution<double> u(0.15, 0.85), big(-3.0, 3.0);
      V7 q;
      for (int i = 0; i < 7; ++i) q(i) = m.q_min[i] + u(rng) * (m.q_max[i] - m.q_min[i]);
      V6 V;
      for (int i = 0; i < 6; ++i) V(i) = big(rng);
      const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
      V7 qd;
      V6 Vo;
      asee::JointGuardReport r;
      const Status st = asee::guard_tip_twist(m, s, J, q, V, false, qd, Vo, r);
      ASSERT_NE(st, Status::kNonFiniteInput);
      if (r.sigma_min <= s.singular_stop) continue;
      // Direction kept: V_out = scale V, and the robot's own inverse gives back qdot.
      EXPECT_LT((Vo - r.scale * V).norm(), 1e-12 * (1 + V.norm()));
      expect_robot_qdot_in_bounds(m, s, q, Vo, qd, c);
      // The scale is the largest that fits: some joint sits on its bound when it is < 1.
      if (r.scale < 1.0 && r.scale > 0.0 && !r.near_singular) {
        const V7 qr = robot_qdot(q, Vo);
        V7 lo, hi;
        asee::joint_velocity_bounds(m, s, q, lo, hi);
        double tight = 1e9;
        for (int i = 0; i < 7; ++i) tight = std::min({tight, std::fabs(qr(i) - hi(i)), std::fabs(qr(i) - lo(i))});
        EXPECT_LT(tight, 1e-9) << c;
      }
    }
  }
}

// A joint inside its soft band that the task pushes further out. The Cartesian path (the
// robot's own inverse) stops the task there. On the joint path the joint is held at its bound
// (0 inside the band) and, where the other six can carry the task (joint 1: saturation in the
// null space), the whole task goes on; where they cannot (joint 4, the elbow: without it the
// arm cannot reach along the shoulder-wrist line), the task stops with kJointLimit.
TEST(JointGuard, StopsAtTheSoftLimitOrLetsTheOtherJointsCarryTheTask) {
  const asee::RobotModel m = asee::fr3_model();
  asee::JointGuardSettings s;
  for (const int j : {0, 3}) {
    const bool carried = j == 0;
    V7 q = ready_pose();
    q(j) = m.q_max[j] - 0.5 * s.limit_margin;  // inside its soft band, near q_max
    const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
    const V6 V = 0.05 * joint_image(J, j);  // its minimum-norm inverse moves joint j up, toward q_max
    ASSERT_GT(robot_qdot(q, V)(j), 0.0);
    V7 qd;
    V6 Vo;
    asee::JointGuardReport r;
    EXPECT_EQ(asee::guard_tip_twist(m, s, J, q, V, false, qd, Vo, r), Status::kJointLimit) << j;
    EXPECT_TRUE(r.joint_limit);
    EXPECT_EQ(Vo.norm(), 0.0) << j;  // the Cartesian path has no null space: the task stops
    const Status st = asee::guard_tip_twist(m, s, J, q, V, true, qd, Vo, r);
    EXPECT_LE(qd(j), 0.0) << j;  // never further out
    EXPECT_LT((J * qd - Vo).norm(), 1e-9) << j;
    if (carried) {
      EXPECT_EQ(st, Status::kOk);
      EXPECT_FALSE(r.joint_limit);
      EXPECT_DOUBLE_EQ(r.scale, 1.0);  // the whole task
      EXPECT_LT((Vo - V).norm(), 1e-12);
    } else {
      EXPECT_EQ(st, Status::kJointLimit) << j;
      EXPECT_LT(r.scale, 1.0);
    }
    V7 lo, hi;
    asee::joint_velocity_bounds(m, s, q, lo, hi);
    for (int i = 0; i < 7; ++i) {
      EXPECT_LE(qd(i), hi(i) + 1e-12) << j << " " << i;
      EXPECT_GE(qd(i), lo(i) - 1e-12) << j << " " << i;
    }
    // Away from the limit the same joint is free.
    EXPECT_NE(asee::guard_tip_twist(m, s, J, q, V6(-V), false, qd, Vo, r), Status::kJointLimit) << j;
    EXPECT_LT(qd(j), 0.0) << j;
  }
}

// At a singularity (sigma_min below singular_stop) the task stops; on the joint path the joints
// climb out along the gradient of sigma_min within the null space, the tip still. The gradient
// is checked against central differences of Eigen's SVD, and the null space against the SVD's.
TEST(JointGuard, JointPathClimbsOutOfASingularityWithTheTipStill) {
  using Svd = Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>>;
  const asee::RobotModel m = asee::panda_model();
  asee::JointGuardSettings s;
  V7 q;  // a sweep start near the elbow (sigma_min 0.0019 m/rad, below singular_stop)
  q << -1.240750, -0.261802, 0.721694, -0.439683, 2.324406, 0.490815, 1.795357;
  const auto sigma = [](const V7& x) { return Svd(tip_jacobian(x)).singularValues()(5); };
  const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
  const double s0 = sigma(q);
  ASSERT_LT(s0, s.singular_stop);
  V7 qd;
  V6 Vo;
  asee::JointGuardReport r;
  EXPECT_EQ(asee::guard_tip_twist(m, s, J, q, V6(V6::Zero()), false, qd, Vo, r), Status::kNearSingular);
  EXPECT_EQ(qd.norm(), 0.0);  // the Cartesian path has no null space
  EXPECT_EQ(asee::guard_tip_twist(m, s, J, q, V6(V6::Zero()), true, qd, Vo, r), Status::kNearSingular);
  EXPECT_EQ(Vo.norm(), 0.0);
  EXPECT_NEAR(qd.norm(), s.nullspace_max, 1e-12);  // all of it below singular_stop
  EXPECT_LT((J * qd).norm(), 1e-12);                               // no tip motion
  V7 g;
  const double h = 1e-6;
  for (int k = 0; k < 7; ++k) {
    V7 dq = V7::Zero();
    dq(k) = h;
    g(k) = (sigma(q + dq) - sigma(q - dq)) / (2 * h);
  }
  const V7 v7 = Svd(J, Eigen::ComputeFullV).matrixV().col(6);  // the null space
  const V7 want = g.dot(v7) * v7;
  EXPECT_GT(qd.normalized().dot(want.normalized()), 1.0 - 1e-6);
  EXPECT_GT(sigma(q + 0.01 * qd.normalized()), s0);  // 0.01 rad along it: further out
  // Far from any singularity there is nothing to climb out of: only the joint centering.
  const V7 q0 = ready_pose();
  asee::guard_tip_twist(m, s, tip_jacobian(q0), q0, V6(V6::Zero()), true, qd, Vo, r);
  EXPECT_LT((tip_jacobian(q0) * qd).norm(), 1e-12);
  EXPECT_FALSE(r.near_singular);
}

TEST(JointGuard, SaysWhenBrakingTowardASoftLimitSlowsTheTwist) {
  const asee::RobotModel m = asee::fr3_model();
  asee::JointGuardSettings s;
  V7 q = ready_pose();
  // Joint 4 2 mrad short of its soft limit: its braking curve allows sqrt(2 0.3 0.002) = 0.035
  // rad/s toward it, far below its speed bound.
  q(3) = m.q_max[3] - s.limit_margin - 0.002;
  const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
  const V6 up = joint_image(J, 3);
  V7 qd;
  V6 Vo;
  asee::JointGuardReport r;
  EXPECT_EQ(asee::guard_tip_twist(m, s, J, q, V6(0.2 * up), false, qd, Vo, r), Status::kOk);
  EXPECT_TRUE(r.joint_braking);
  EXPECT_FALSE(r.joint_limit);
  EXPECT_NEAR(qd(3), std::sqrt(2.0 * s.brake_acc * 0.002), 1e-9);
  // Moving away from the limit, or slowly enough, nothing brakes.
  EXPECT_EQ(asee::guard_tip_twist(m, s, J, q, V6(-0.2 * up), false, qd, Vo, r), Status::kOk);
  EXPECT_FALSE(r.joint_braking);
  EXPECT_EQ(asee::guard_tip_twist(m, s, J, q, V6(0.01 * up), false, qd, Vo, r), Status::kOk);
  EXPECT_FALSE(r.joint_braking);
  // Far from every limit, with a tenth of the speed bounds (0.26 rad/s for joint 4, whose
  // braking curve allows 1.1 rad/s 2 rad from its limit), a fast twist is bounded by speed.
  s.velocity_fraction = 0.1;
  const V7 q0 = ready_pose();
  const Eigen::Matrix<double, 6, 7> J0 = tip_jacobian(q0);
  EXPECT_EQ(asee::guard_tip_twist(m, s, J0, q0, V6(10.0 * joint_image(J0, 3)), false, qd, Vo, r), Status::kOk);
  EXPECT_TRUE(r.velocity_bound);
  EXPECT_FALSE(r.joint_braking);
}

TEST(JointGuard, SlowsNearTheElbowSingularityAndStopsAtIt) {
  const asee::RobotModel m = asee::panda_model();
  asee::JointGuardSettings s;
  V6 V;
  V << 0.02, 0.01, -0.03, 0.2, -0.1, 0.3;
  double last_scale = 2.0;
  for (double q4 : {-1.2, -0.9, -0.7, -0.6, -0.52, -0.48, -0.4675}) {
  // From the ready pose, joint 4 toward the stretched elbow (q4 ~ -0.467 rad, where the two
  // 0.0825 m offsets line up): sigma_min falls to ~0.
    V7 q = ready_pose();
    q(3) = q4;
    const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
    const double smin = Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>>(J).singularValues()(5);
    V7 qd;
    V6 Vo;
    asee::JointGuardReport r;
    const Status st = asee::guard_tip_twist(m, s, J, q, V, false, qd, Vo, r);
    EXPECT_NEAR(r.sigma_min, smin, 1e-6);
    if (smin < s.singular_threshold) {
      EXPECT_EQ(st, Status::kNearSingular);
      EXPECT_LE(r.scale, smin / s.singular_threshold + 1e-12);
    }
    if (smin <= s.singular_stop) {
      EXPECT_EQ(Vo.norm(), 0.0);
    }
    EXPECT_TRUE(qd.allFinite());
    EXPECT_LE(r.scale, last_scale + 1e-12) << q4;
    last_scale = r.scale;
  }
  EXPECT_EQ(last_scale, 0.0);
}

// Leaving a singular neighbourhood the twist is not slowed (the joint speeds fall as
// 1 / sigma_min by themselves); approaching it, it is, down to the stop. Whether a twist leaves
// is judged against sigma_min of the SVD a small step along the robot's inverse either way
// (Eigen's JacobiSVD and pseudo-inverse, not the guard's gradient): over random twists at three
// poses near the stretched elbow the guard says so (sigma_away) and does not slow it, and
// slows the twists that approach unless the caller's trend says sigma_min rose.
TEST(JointGuard, SlowsOnlyWhileSigmaFalls) {
  const asee::RobotModel m = asee::panda_model();
  asee::JointGuardSettings s;
  const auto sigma_at = [](const V7& q) {
    return Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>>(tip_jacobian(q)).singularValues()(5);
  };
  int away = 0, toward = 0;
  for (double q4 : {-0.6, -0.52, -0.49}) {
    V7 q = ready_pose();
    q(3) = q4;  // near the stretched elbow: sigma_min below the threshold
    const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
    const Eigen::Matrix<double, 7, 6> Jp = J.completeOrthogonalDecomposition().pseudoInverse();
    auto rng = rng_for(91, static_cast<int>(q4 * -100));
    std::uniform_real_distribution<double> lin(-3e-4, 3e-4), ang(-3e-3, 3e-3);  // small: no velocity bound binds
    for (int c = 0; c < 40; ++c) {
      V6 V;
      V << lin(rng), lin(rng), lin(rng), ang(rng), ang(rng), ang(rng);
      const double h = 1e-3 / (Jp * V).norm();  // a 1 mrad step of the joints
      const double rate = (sigma_at(q + h * Jp * V) - sigma_at(q - h * Jp * V)) / (2 * h);  // [m/rad per s]
      if (std::abs(rate) < 1e-4 * V.norm()) continue;  // along the neighbourhood: either may hold
      V7 qd;
      V6 Vo;
      asee::JointGuardReport plain, trend;
      EXPECT_EQ(asee::guard_tip_twist(m, s, J, q, V, false, qd, Vo, plain, false), Status::kNearSingular);
      ASSERT_LT(plain.sigma_min, s.singular_threshold);
      ASSERT_GT(plain.sigma_min, s.singular_stop);
      EXPECT_TRUE(plain.near_singular) << "still reported";
      EXPECT_EQ(plain.sigma_away, rate > 0) << q4 << " " << c;
      if (rate > 0) {
        ++away;
        EXPECT_EQ(plain.scale, 1.0);
        EXPECT_LT((Vo - V).norm(), 1e-15);
      } else {
        ++toward;
        EXPECT_NEAR(plain.scale, asee::singular_slowdown(s, plain.sigma_min), 1e-12);
        EXPECT_LT(plain.scale, 1.0);
        asee::guard_tip_twist(m, s, J, q, V, false, qd, Vo, trend, true);  // the caller saw sigma_min rise
        EXPECT_EQ(trend.scale, 1.0);
      }
    }
  }
  EXPECT_GT(away, 20);
  EXPECT_GT(toward, 20);
}

// V_keep (the force law's v_z) gets back what the bounds leave once a fast turn has scaled the
// twist: the rest keeps the whole twist's factor, the robot's own inverse gives back qdot, every
// joint stays inside its bounds, and none of it while a joint at its soft limit is pushed on.
TEST(JointGuard, GivesTheKeptPartWhatTheBoundsLeave) {
  const int n = seed_count(200);
  int given = 0;
  for (const asee::RobotModel& m : {asee::panda_model(), asee::fr3_model()}) {
    asee::JointGuardSettings s;
    for (int c = 0; c < n; ++c) {
      auto rng = rng_for(73, c);
      std::uniform_real_distribution<double> u(0.15, 0.85), w(-2.0, 2.0), v(-0.01, 0.01);
      V7 q;
      for (int i = 0; i < 7; ++i) q(i) = m.q_min[i] + u(rng) * (m.q_max[i] - m.q_min[i]);
      V6 keep = V6::Zero(), V = V6::Zero();
      for (int i = 0; i < 3; ++i) keep(i) = v(rng);  // a slow translation of the tip
      V = keep;
      for (int i = 3; i < 6; ++i) V(i) = w(rng);  // with a fast turn
      const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
      V7 qd;
      V6 Vo;
      asee::JointGuardReport r;
      const Status st = asee::guard_tip_twist(m, s, J, q, V, false, qd, Vo, r, false, keep);
      ASSERT_NE(st, Status::kNonFiniteInput);
      if (r.sigma_min <= s.singular_stop) continue;
      EXPECT_GE(r.scale_keep, r.scale - 1e-15) << c;
      EXPECT_LE(r.scale_keep, asee::singular_factor(s, r.sigma_min, r.sigma_away) + 1e-15) << c;
      if (r.joint_limit) {
        EXPECT_EQ(r.scale_keep, r.scale) << c;
      }
      EXPECT_LT((Vo - (r.scale * V + (r.scale_keep - r.scale) * keep)).norm(), 1e-12 * (1 + V.norm())) << c;
      expect_robot_qdot_in_bounds(m, s, q, Vo, qd, c);
      // Without V_keep the same call scales the whole twist by the same factor.
      V7 qd0;
      V6 Vo0;
      asee::JointGuardReport r0;
      asee::guard_tip_twist(m, s, J, q, V, false, qd0, Vo0, r0);
      EXPECT_EQ(r0.scale, r.scale) << c;
      EXPECT_LT((Vo0 - r0.scale * V).norm(), 1e-12 * (1 + V.norm())) << c;
      if (r.scale < 0.5 && r.scale_keep > 2.0 * r.scale) ++given;
    }
  }
  EXPECT_GT(given, 0) << "no draw where the turn held the translation back";
}

// The null-space centering is made of the same inverse as the task: near a singularity it is
// faded with the task while sigma_min falls, and whole while it rises.
TEST(JointGuard, FadesTheNullSpaceTermWhileSigmaFalls) {
  const asee::RobotModel m = asee::panda_model();
  asee::JointGuardSettings s;
  V7 q = ready_pose();
  q(0) = 1.5;   // joint 1 off mid-range: a centering term to fade
  q(3) = -0.52;  // near the stretched elbow: sigma_min below the threshold
  const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
  const V6 V = V6::Zero();
  V7 qf, qr;
  V6 Vo;
  asee::JointGuardReport falling, rising;
  asee::guard_tip_twist(m, s, J, q, V, true, qf, Vo, falling, false);
  asee::guard_tip_twist(m, s, J, q, V, true, qr, Vo, rising, true);
  ASSERT_LT(falling.sigma_min, s.singular_threshold);
  ASSERT_GT(falling.sigma_min, s.singular_stop);
  ASSERT_GT(qr.norm(), 1e-3);
  EXPECT_LT((J * qr).norm(), 1e-9 * (1 + qr.norm())) << "no tip motion";
  EXPECT_LT((qf - asee::singular_slowdown(s, falling.sigma_min) * qr).norm(), 1e-9);
  // Away from singularities the term is whole whatever the trend.
  V7 q0 = ready_pose();
  q0(0) = 1.5;
  const Eigen::Matrix<double, 6, 7> J0 = tip_jacobian(q0);
  asee::guard_tip_twist(m, s, J0, q0, V, true, qf, Vo, falling, false);
  asee::guard_tip_twist(m, s, J0, q0, V, true, qr, Vo, rising, true);
  ASSERT_GE(falling.sigma_min, s.singular_threshold);
  EXPECT_LT((qf - qr).norm(), 1e-15);
  EXPECT_GT(qf.norm(), 1e-3);
}

// The task comes first on the joint path: the null-space term (centering, written out again
// here) never cuts the twist below what the bounds leave the task alone, though its projection
// can push a joint toward the soft limit it brakes at. Random poses with a joint inside its
// braking zone, random twists; the robot's inverse is Eigen's complete orthogonal
// decomposition. The draws must include poses where the centering alone would have cut the task.
TEST(JointGuard, TheNullSpaceTermNeverCutsTheTask) {
  const asee::RobotModel m = asee::panda_model();
  const asee::JointGuardSettings s;
  const int n = seed_count(400);
  int checked = 0, centering_would_cut = 0;
  for (int c = 0; c < n; ++c) {
    std::mt19937_64 g = rng_for(0x7A5CF1, c);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    V7 q;
    for (int i = 0; i < 7; ++i) q(i) = 0.5 * (m.q_min[i] + m.q_max[i]) + 0.7 * u(g) * 0.5 * (m.q_max[i] - m.q_min[i]);
    const int j = static_cast<int>(std::floor(3.5 * (u(g) + 1.0))) % 7;  // this joint in its braking zone
    const bool top = u(g) > 0;
    const double into = 0.02 * (0.5 * (u(g) + 1.0));                     // 0-20 mm rad short of the soft limit
    q(j) = top ? m.q_max[j] - s.limit_margin - into : m.q_min[j] + s.limit_margin + into;
    const Eigen::Matrix<double, 6, 7> J = tip_jacobian(q);
    if (Eigen::JacobiSVD<Eigen::Matrix<double, 6, 7>>(J).singularValues()(5) < 2 * s.singular_threshold) continue;
    V6 V;
    for (int i = 0; i < 3; ++i) V(i) = 0.03 * u(g);
    for (int i = 3; i < 6; ++i) V(i) = 0.3 * u(g);
    V7 lo, hi;
    asee::joint_velocity_bounds(m, s, q, lo, hi);
    const V7 a = robot_qdot(q, V);
    const auto scale_of = [&](const V7& b) {  // largest x in [0, 1] with lo <= x a + b <= hi
      double x = 1.0;
      for (int i = 0; i < 7; ++i) {
        if (b(i) > hi(i) + 1e-12 || b(i) < lo(i) - 1e-12) return 0.0;
        if (a(i) > 0) x = std::min(x, (hi(i) - b(i)) / a(i));
        if (a(i) < 0) x = std::min(x, (lo(i) - b(i)) / a(i));
      }
      return std::max(x, 0.0);
    };
    const double alone = scale_of(V7::Zero());
    // The centering term of JointGuardSettings, projected into the null space and scaled into the bounds.
    V7 z;
    for (int i = 0; i < 7; ++i) {
      const double mid = 0.5 * (m.q_min[i] + m.q_max[i]), half = 0.5 * (m.q_max[i] - m.q_min[i]);
      z(i) = std::clamp(s.nullspace_gain * (mid - q(i)) / half, -s.nullspace_max, s.nullspace_max);
    }
    V7 b = z - robot_qdot(q, J * z);
    double fit = 1.0;
    for (int i = 0; i < 7; ++i) {
      if (b(i) > 0) fit = std::min(fit, hi(i) / b(i));
      if (b(i) < 0) fit = std::min(fit, lo(i) / b(i));
    }
    b *= std::max(fit, 0.0);
    if (scale_of(b) < alone - 1e-6) ++centering_would_cut;
    V7 qd;
    V6 Vo;
    asee::JointGuardReport r;
    ASSERT_NE(asee::guard_tip_twist(m, s, J, q, V, true, qd, Vo, r), Status::kNonFiniteInput);
    ++checked;
    EXPECT_GE(r.scale, alone - 1e-9) << c;
    EXPECT_LT((J * qd - Vo).norm(), 1e-9 * (1 + qd.norm())) << c;
    for (int i = 0; i < 7; ++i) {
      EXPECT_LE(qd(i), hi(i) + 1e-12) << c << " joint " << i;
      EXPECT_GE(qd(i), lo(i) - 1e-12) << c << " joint " << i;
    }
  }
  EXPECT_GT(checked, n / 2);
  EXPECT_GT(centering_would_cut, 0) << "no draw where the centering takes the task's room";
  std::printf("null space vs task: %d poses, centering alone would cut the task in %d\n", checked, centering_would_cut);
}

// ---- the 1 kHz shaper -----------------------------------------------------------------------
// Random target steps at the control rate; the robot executes the Cartesian command with its
// own inverse. Its joint velocity, acceleration and jerk (finite differences at 1 ms, as
// libfranka computes them) and the command's Cartesian ones stay inside the model's limits.
TEST(JointSpaceShaper, FiniteDifferencesStayInsideTheLimits) {
  const int n = seed_count(6);
  for (const asee::RobotModel& m : {asee::panda_model(), asee::fr3_model()}) {
    for (auto path : {asee::CommandPath::kCartesianVelocity, asee::CommandPath::kJointVelocity}) {
      for (int c = 0; c < n; ++c) {
        auto rng = rng_for(91, c);
        std::uniform_real_distribution<double> lin(-0.05, 0.05), ang(-1.0, 1.0);
        asee::JointSpaceShaper<double> sh(arm_setup(m, path), asee::JointShaperSettings{});
        V7 q = ready_pose(), qd_prev = V7::Zero(), a_prev = V7::Zero();
        V6 v_prev = V6::Zero(), va_prev = V6::Zero();
        double worst_joint = 0, worst_cart = 0;
        for (int k = 0; k < 5000; ++k) {
          if (k % 33 == 0) {
            V6 V;
            V << lin(rng), lin(rng), lin(rng), ang(rng), ang(rng), ang(rng);
            if (k > 2000) V.setZero();  // come to rest (the tip; the null space may still move)
            sh.set_target_tip_twist(V);
          }
          asee::JointShaperOutput o;
          sh.step(q, o);
          ASSERT_TRUE(o.qdot.allFinite() && o.tip_twist_base.allFinite());
          const V7 qd = path == asee::CommandPath::kCartesianVelocity ? robot_qdot(q, o.tip_twist_base) : o.qdot;
          const V7 a = (qd - qd_prev) / 1e-3, j = (a - a_prev) / 1e-3;
          for (int i = 0; i < 7; ++i) {
            worst_joint = std::max({worst_joint, std::fabs(qd(i)) / std::max(m.qdot_upper(i, q(i)), -m.qdot_lower(i, q(i))),
                                    std::fabs(a(i)) / m.qddot_max[i], std::fabs(j(i)) / m.qdddot_max[i]});
          }
          const V6 va = (o.tip_twist_base - v_prev) / 1e-3, vj = (va - va_prev) / 1e-3;
          const asee::CartesianLimits& cl = m.cartesian;
          worst_cart = std::max({worst_cart, o.tip_twist_base.head<3>().norm() / cl.max_lin_vel,
                                 o.tip_twist_base.tail<3>().norm() / cl.max_rot_vel, va.head<3>().norm() / cl.max_lin_acc,
                                 va.tail<3>().norm() / cl.max_rot_acc, vj.head<3>().norm() / cl.max_lin_jerk,
                                 vj.tail<3>().norm() / cl.max_rot_jerk});
          qd_prev = qd;
          a_prev = a;
          v_prev = o.tip_twist_base;
          va_prev = va;
          q += qd * 1e-3;
        }
        // The stream uses at most half of each limit by design; the products J_dot q_dot add a
        // little. 0.75 leaves that room and still fails on any real excess.
        EXPECT_LT(worst_joint, 0.75) << m.name << " " << asee::to_string(path) << " case " << c;
        EXPECT_LT(worst_cart, 0.75) << m.name << " " << asee::to_string(path) << " case " << c;
        EXPECT_LT(v_prev.norm(), 1e-9) << "the tip comes to rest";
        if (path == asee::CommandPath::kCartesianVelocity) {
          EXPECT_LT(qd_prev.norm(), 1e-9) << "so do the joints";
        }
      }
    }
  }
}

TEST(JointSpaceShaper, TracksAConstantTwistExactly) {
  asee::JointSpaceShaper<double> sh(arm_setup(asee::fr3_model()), asee::JointShaperSettings{});
  V6 V;
  V << 0.01, -0.02, 0.015, 0.2, 0.1, -0.3;
  sh.set_target_tip_twist(V);
  V7 q = ready_pose();
  asee::JointShaperOutput o;
  for (int k = 0; k < 2000; ++k) {
    sh.step(q, o);
    q += o.qdot * 1e-3;
  }
  EXPECT_EQ(o.status, Status::kOk);
  EXPECT_LT((o.tip_twist_base - V).norm(), 1e-6 * V.norm());
}

TEST(JointSpaceShaper, NonFiniteInputsBrakeToRest) {
  asee::JointSpaceShaper<double> sh(arm_setup(asee::panda_model()), asee::JointShaperSettings{});
  V6 V;
  V << 0.02, 0, 0, 0, 0, 0.5;
  sh.set_target_tip_twist(V);
  V7 q = ready_pose();
  asee::JointShaperOutput o;
  for (int k = 0; k < 500; ++k) sh.step(q, o);
  V7 bad = q;
  bad(2) = std::nan("");
  EXPECT_EQ(sh.step(bad, o), Status::kNonFiniteInput);
  EXPECT_TRUE(o.qdot.allFinite());
  for (int k = 0; k < 2000; ++k) sh.step(bad, o);
  EXPECT_EQ(o.qdot.norm(), 0.0);
  EXPECT_EQ(sh.set_target_tip_twist(V6::Constant(std::nan(""))), Status::kNonFiniteInput);
}

// ---- ProbeController: settings and the status contract --------------------------------------
// The controller on the A-SEE 2.0 probe mount, the one tip_jacobian() and robot_qdot() use.
struct MountedController : asee::ProbeController<double> {
  MountedController() {
    auto s = settings();
    s.flange_T_probe = asee::asee2::flange_T_probe<double>();
    configure(s);
  }
};
using In = asee::ControlInput<double>;
using Out = asee::ControlOutput<double>;

In scanning(double now = 1.0) {
  In in;
  in.normal_probe = Eigen::Vector3d(0.1, -0.05, 1.0).normalized();
  in.normal_valid = true;
  in.normal_time = now;
  in.force_z = 2.0;
  in.force_time = now;
  in.near_dz = 0.1;
  in.now = now;
  in.dt = 1.0 / 30.0;
  in.q = ready_pose();
  return in;
}

TEST(ProbeControllerSettings, ValidateRejectsContradictions) {
  asee::ProbeControllerSettings<double> s;
  EXPECT_EQ(asee::validate(s), "");
  s.force.force_ref = s.safety.force_cap;
  ASSERT_NE(asee::validate(s), "");
  EXPECT_NE(asee::validate(s).find("force_cap"), std::string::npos);
  MountedController c;
  EXPECT_EQ(c.configure(s), Status::kInvalidArgument);
  EXPECT_EQ(c.settings().force.force_ref, asee::ForceLawSettings{}.force_ref);  // unchanged
  s = {};
  s.force.contact_force = 12.0;
  EXPECT_NE(asee::validate(s), "");
  s = {};
  s.safety.max_linear_speed = 5.0;  // above the Panda's 1.7 m/s
  EXPECT_NE(asee::validate(s), "");
  s = {};
  s.joint_guard.singular_stop = s.joint_guard.singular_threshold;
  EXPECT_NE(asee::validate(s), "");
  s = {};
  s.moving_average.window = 0;
  EXPECT_NE(asee::validate(s), "");
}

// A zero normal claimed valid must not keep the watchdog quiet (it is not stored by the
// average, so the PD law would turn on a stale mean).
TEST(ProbeControllerContract, ZeroNormalDoesNotFeedTheWatchdog) {
  MountedController c;
  In in = scanning(0.0);
  Out o;
  ASSERT_EQ(c.update(in, o), Status::kOk);
  const double timeout = c.settings().safety.normal_timeout;
  Status st = Status::kOk;
  for (int k = 1; k <= 30; ++k) {
    in.now = k / 30.0;
    in.force_time = in.now;
    in.normal_time = in.now;
    in.normal_probe = k % 2 ? Eigen::Vector3d::Zero() : Eigen::Vector3d::Constant(std::nan(""));
    in.normal_valid = true;
    st = c.update(in, o);
    if (in.now > timeout + 1e-9) {
      EXPECT_EQ(st, Status::kWatchdogTimeout) << k;
      EXPECT_TRUE(o.flags.watchdog);
      EXPECT_EQ(o.twist_body(3), 0.0);
      EXPECT_EQ(o.twist_body(4), 0.0);
    }
  }
}

// The skin pushes along its normal and the sensor reads the part along probe z: tilted 40 deg,
// F_z = 0.9 cap is a contact force of 0.9 / cos 40 deg = 1.17 caps.
TEST(ProbeControllerContract, TheCapJudgesTheForceAlongTheNormal) {
  const asee::SafetySettings sf;
  const double tilt = 40.0 * asee::kRadPerDeg<double>;
  for (double t : {0.0, tilt}) {
    MountedController c;
    In in = scanning();
    in.normal_probe = Eigen::Vector3d(std::sin(t), 0.0, std::cos(t));
    in.force_z = 0.9 * sf.force_cap;
    Out o;
    const Status st = c.update(in, o);
    EXPECT_NEAR(o.force_normal, in.force_z / std::cos(t), 1e-9);
    EXPECT_EQ(st == Status::kForceCapExceeded, t > 0.0) << asee::to_string(st);
  }
}

TEST(ProbeControllerContract, EveryStatusCarriesTheCommandItNames) {
  const asee::SafetySettings sf;
  Out o;
  {  // kOk: the laws' command, orientation and force live
    MountedController c;
    In in = scanning();
    EXPECT_EQ(c.update(in, o), Status::kOk);
    EXPECT_GT(o.twist_body.tail<3>().head<2>().norm(), 0.0);
    EXPECT_GT(o.twist_body(2), 0.0);  // 2 N < 3.5 N: press
  }
  {  // kForceCapExceeded: the retraction, to be sent
    MountedController c;
    In in = scanning();
    in.force_z = sf.force_cap + 1.0;
    EXPECT_EQ(c.update(in, o), Status::kForceCapExceeded);
    EXPECT_DOUBLE_EQ(o.twist_body(2), -sf.retract_speed);
    EXPECT_EQ(o.twist_body.tail<3>().norm(), 0.0);
    EXPECT_LT(o.tip_twist_base.head<3>().dot(o.base_T_probe.linear().col(2)), 0.0);  // away from the body
    EXPECT_LT(o.qdot.norm() > 0.0 ? 0.0 : 1.0, 0.5);                                  // it moves
  }
  {  // kForceStale: v_z = 0, orientation live
    MountedController c;
    In in = scanning();
    in.force_time = in.now - 1.0;
    EXPECT_EQ(c.update(in, o), Status::kForceStale);
    EXPECT_EQ(o.twist_body(2), 0.0);
    EXPECT_GT(o.twist_body.tail<3>().head<2>().norm(), 0.0);
  }
  {  // kWatchdogTimeout: orientation held, force live
    MountedController c;
    In in = scanning();
    in.normal_valid = false;
    EXPECT_EQ(c.update(in, o), Status::kWatchdogTimeout);
    EXPECT_EQ(o.twist_body(3), 0.0);
    EXPECT_EQ(o.twist_body(4), 0.0);
    EXPECT_GT(o.twist_body(2), 0.0);
  }
  {  // kNearSingular: slowed in proportion, direction kept
    MountedController c, ref;
    In in = scanning();
    in.q(3) = -0.55;  // 5 deg from the stretched elbow: sigma_min ~ 0.012
    Out r;
    In in_ref = scanning();
    ref.update(in_ref, r);
    EXPECT_EQ(c.update(in, o), Status::kNearSingular);
    EXPECT_TRUE(o.flags.near_singular);
    EXPECT_LT(o.twist_body.norm(), r.twist_body.norm());
    EXPECT_LT((o.twist_body.normalized() - r.twist_body.normalized()).norm(), 1e-9);
    const V6 moved = tip_jacobian(in.q) * o.qdot;  // the joint path moves the tip the same way
    EXPECT_GT(moved.normalized().dot(o.tip_twist_base.normalized()), 1.0 - 1e-9);
  }
  {  // kJointLimit: the task stops where it would push a joint further out; never further
    asee::ProbeControllerSettings<double> s;
    int stopped = 0;
    for (int sx : {-1, 1})
      for (int sy : {-1, 1})
        for (int st : {-1, 1}) {
          MountedController c;
          In in = scanning();
          in.q(0) = s.robot.q_max[0] - 0.5 * s.joint_guard.limit_margin;
          in.joystick = {double(sx), double(sy), double(st)};
          in.normal_probe = Eigen::Vector3d(0.2 * sx, 0.2 * sy, 1.0).normalized();
          const Status status = c.update(in, o);
          EXPECT_LE(o.qdot(0), 0.0);
          EXPECT_LE(robot_qdot(in.q, o.tip_twist_base)(0), 1e-12);
          if (status == Status::kJointLimit) {  // stopped there, or slowed by a braking curve
            EXPECT_TRUE(o.flags.joint_limit || o.flags.joint_braking);
            if (o.flags.joint_limit) {
              ++stopped;
              EXPECT_EQ(o.tip_twist_base.norm(), 0.0);
            }
          }
        }
    EXPECT_GT(stopped, 0);
  }
  {  // kNonFiniteInput (q) and kInvalidArgument (dt): no motion
    MountedController c;
    In in = scanning();
    in.q(1) = std::nan("");
    EXPECT_EQ(c.update(in, o), Status::kNonFiniteInput);
    EXPECT_EQ(o.tip_twist_base.norm() + o.qdot.norm() + o.twist_body.norm(), 0.0);
    in = scanning();
    in.dt = 0.0;
    EXPECT_EQ(c.update(in, o), Status::kInvalidArgument);
    EXPECT_EQ(o.tip_twist_base.norm() + o.qdot.norm() + o.twist_body.norm(), 0.0);
  }
}

}  // namespace
