// SPDX-License-Identifier: MIT
// The test-side arm checked on its own, so that "0 reflexes" in the sweep means something:
// the KDL chain against the library's FK once (an oracle of the DH table both wrote out) and
// against its own finite differences, the undamped inverse's laws, the elbow singularity's
// angle, and each check firing on a command built to break it (and not on a smooth one).
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "asee/robot/serial_kinematics.hpp"
#include "asee/core/asee2_rig.hpp"
#include "safety/arm_model.hpp"

namespace {

using namespace asee_test::safety;

asee::RobotModel robot() { return test_robot(); }

Vector7 random_q(const asee::RobotModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vector7 q;
  for (int i = 0; i < 7; ++i) q(i) = m.q_min[i] + (m.q_max[i] - m.q_min[i]) * u(rng);
  return q;
}

TEST(ArmModel, OracleIsTheRightRelease) {
  // Each Franka binary links one release; only 0.21.2 (the FR3's) has the position-dependent
  // table. The iiwa's links none.
  const std::string v = asee_test::franka_oracle::version(), arm = asee_test::franka_oracle::arm_name();
  EXPECT_EQ(arm, v == "0.21.2" ? "fr3" : v == "0.9.2" ? "panda" : "iiwa14") << v;
  EXPECT_EQ(asee_test::franka_oracle::has_rate_limiter(), v != "none");
  EXPECT_EQ(asee_test::franka_oracle::has_velocity_table(), v == "0.21.2");
  EXPECT_EQ(robot().name, arm);
}

// The maker's description (support/kdl_arms.hpp) and the library's, through two implementations.
TEST(ArmModel, KdlChainMatchesTheLibraryKinematics) {
  const Eigen::Isometry3d flange_T_probe = asee::asee2::flange_T_probe<double>();
  KdlArm kdl(flange_T_probe);
  ASSERT_EQ(kdl.joints(), 7u);
  asee::SerialKinematics<double> lib(robot().kinematics, flange_T_probe);
  std::mt19937_64 rng(11);
  for (int n = 0; n < 200; ++n) {
    const Vector7 q = random_q(robot(), rng);
    Eigen::Isometry3d T_lib;
    Matrix67 J_lib;
    ASSERT_EQ(lib.jacobian(q, J_lib, T_lib), asee::Status::kOk);
    const Eigen::Isometry3d T = kdl.forward(q);
    EXPECT_LT((T.matrix() - T_lib.matrix()).cwiseAbs().maxCoeff(), 1e-12) << n;
    EXPECT_LT((kdl.jacobian(q) - J_lib).cwiseAbs().maxCoeff(), 1e-12) << n;
  }
}

TEST(ArmModel, KdlJacobianMatchesFiniteDifferencesOfKdlFk) {
  KdlArm kdl(asee::asee2::flange_T_probe<double>());
  std::mt19937_64 rng(12);
  const double h = 1e-6;
  for (int n = 0; n < 50; ++n) {
    const Vector7 q = random_q(robot(), rng);
    const Matrix67 J = kdl.jacobian(q);
    for (int i = 0; i < 7; ++i) {
      Vector7 qp = q, qm = q;
      qp(i) += h;
      qm(i) -= h;
      const Eigen::Isometry3d Tp = kdl.forward(qp), Tm = kdl.forward(qm);
      const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::Vector3d w = rotation_log(Tp.linear() * Tm.linear().transpose()) / (2 * h);
      EXPECT_LT((v - J.block<3, 1>(0, i)).norm(), 1e-7) << n << " joint " << i;
      EXPECT_LT((w - J.block<3, 1>(3, i)).norm(), 1e-7) << n << " joint " << i;
    }
  }
}

// The robot's inverse as modelled: J J^+ V = V and J^+ V = J^T (J J^T)^-1 V (no damping).
TEST(ArmModel, InverseIsUndampedMinimumNorm) {
  KdlArm kdl(asee::asee2::flange_T_probe<double>());
  std::mt19937_64 rng(13);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int n = 0; n < 100; ++n) {
    const Matrix67 J = kdl.jacobian(random_q(robot(), rng));
    if (sigma_min(J) < 1e-3) continue;
    Vector6 V;
    for (int i = 0; i < 6; ++i) V(i) = g(rng);
    Eigen::CompleteOrthogonalDecomposition<Matrix67> cod(J);
    const Vector7 qd = cod.solve(V);
    const Vector7 ref = J.transpose() * (J * J.transpose()).ldlt().solve(V);
    EXPECT_LT((J * qd - V).norm(), 1e-9 * V.norm() / sigma_min(J)) << n;
    EXPECT_LT((qd - ref).norm(), 1e-8 * (1 + ref.norm())) << n;
  }
}

// The shoulder-to-wrist distance (joint 2 origin to joint 5 origin) is largest at q4*, about
// -0.467 rad on a Franka, 0 on the iiwa: KDL's intermediate frames, independent of the formula
// in elbow_singular_q4(). Both chains have two segments per joint.
TEST(ArmModel, ElbowSingularityIsTheStretchedArm) {
  const double q4 = elbow_singular_q4();
  EXPECT_NEAR(q4, robot().name == std::string("iiwa14") ? 0.0 : -0.467, 5e-4);
  KDL::Chain c = arm_chain(Eigen::Isometry3d::Identity());
  KDL::ChainFkSolverPos_recursive fk(c);
  const auto dist = [&](double a) {
    KDL::JntArray q(7);
    q(3) = a;
    q(1) = 0.3;
    q(5) = 1.0;
    KDL::Frame s, w;
    fk.JntToCart(q, s, 4);   // rows 1, 2: joint 2 origin
    fk.JntToCart(q, w, 10);  // rows 1..5: joint 5 origin
    return (w.p - s.p).Norm();
  };
  const double h = 1e-5;
  EXPECT_NEAR((dist(q4 + h) - dist(q4 - h)) / (2 * h), 0.0, 1e-8);
  EXPECT_GT(dist(q4), dist(q4 + 0.05));
  EXPECT_GT(dist(q4), dist(q4 - 0.05));
  // The tip Jacobian's smallest singular value there, for the record.
  KdlArm kdl(asee::asee2::flange_T_probe<double>());
  Vector7 q;
  q << 0.0, 0.3, 0.0, q4, 0.0, 1.0, 0.0;
  std::printf("sigma_min of the tip Jacobian at q4* = %.4f rad (q2 = 0.3, q6 = 1.0): %.4f; at q4 = -1.5: %.4f\n", q4,
              sigma_min(kdl.jacobian(q)), [&] {
                Vector7 r = q;
                r(3) = -1.5;
                return sigma_min(kdl.jacobian(r));
              }());
}

Vector7 mid(const asee::RobotModel& m) {
  Vector7 q;
  for (int i = 0; i < 7; ++i) q(i) = 0.5 * (m.q_min[i] + m.q_max[i]);
  return q;
}

// A 0.1 m/s step from rest has a jerk of 1e5 m/s^3: libfranka's limitRate would smooth it.
TEST(ArmModel, CartesianStepIsChangedByLimitRate) {
  if (!asee_test::franka_oracle::has_rate_limiter()) GTEST_SKIP() << "no rate limiter on this arm's interface";
  ArmModel arm(robot(), CommandKind::kCartesian, asee::asee2::flange_T_probe<double>(), mid(robot()));
  Vector6 V = Vector6::Zero();
  V(0) = 0.1;
  arm.step_cartesian(V);
  EXPECT_EQ(arm.report().count[kLimitRate], 1);
  EXPECT_EQ(arm.report().first[kLimitRate].index, 0);
  EXPECT_GT(arm.report().worst_limit_rate_change, 0.09);
}

// A slow smoothstep ramp to 0.05 m/s and 0.2 rad/s over 0.5 s, then back: within every limit
// and a fixed point of limitRate at every sample.
TEST(ArmModel, SmoothCartesianRampIsAFixedPointOfLimitRate) {
  if (!asee_test::franka_oracle::has_rate_limiter()) GTEST_SKIP() << "no rate limiter on this arm's interface";
  ArmModel arm(robot(), CommandKind::kCartesian, asee::asee2::flange_T_probe<double>(), mid(robot()));
  Vector6 dir;
  dir << 0.05, -0.02, 0.03, 0.1, 0.2, -0.1;
  for (int k = 0; k <= 1000; ++k) {
    const double x = std::min(k, 1000 - k) / 500.0;  // 0 -> 1 -> 0
    const double s = x * x * x * (10 - 15 * x + 6 * x * x);
    arm.step_cartesian(s * dir);
  }
  EXPECT_EQ(arm.report().reflexes(), 0) << arm.report().worst_limit_rate_change;
  EXPECT_LT(arm.report().worst_limit_rate_change, 1e-12);
  EXPECT_GT(arm.report().worst_vel_ratio, 0.0);
}

TEST(ArmModel, JointChecksFireOnTheirOwnLimit) {
  const asee::RobotModel m = robot();
  const Eigen::Isometry3d fp = asee::asee2::flange_T_probe<double>();
  {  // jerk only: 1 ms at an acceleration of 0.9 qddot_max from rest is a jerk of 900 qddot_max
    ArmModel arm(m, CommandKind::kJoint, fp, mid(m));
    Vector7 v = Vector7::Zero();
    v(1) = 0.9 * m.qddot_max[1] * ArmModel::kT;
    arm.step_joint(v);
    EXPECT_EQ(arm.report().count[kJointJerk], 1);
    EXPECT_EQ(arm.report().first[kJointJerk].index, 1);
    EXPECT_EQ(arm.report().count[kJointAcceleration], 0);
    EXPECT_EQ(arm.report().count[kJointVelocity], 0);
    // libfranka's limitRate limits the jerk too (on a Franka)
    EXPECT_EQ(arm.report().count[kLimitRate], asee_test::franka_oracle::has_rate_limiter() ? 1 : 0);
  }
  {  // acceleration: a step of 2 qddot_max T
    ArmModel arm(m, CommandKind::kJoint, fp, mid(m));
    Vector7 v = Vector7::Zero();
    v(4) = 2 * m.qddot_max[4] * ArmModel::kT;
    arm.step_joint(v);
    EXPECT_EQ(arm.report().count[kJointAcceleration], 1);
    EXPECT_EQ(arm.report().first[kJointAcceleration].index, 4);
  }
  {  // velocity, ramped at a legal jerk and acceleration (no other flag) past the bound
    ArmModel arm(m, CommandKind::kJoint, fp, mid(m));
    const int j = 2;
    const double A = 0.5 * m.qddot_max[j], Jmax = 0.5 * m.qdddot_max[j];
    double v = 0, a = 0;
    for (int k = 0; k < 2000; ++k) {
      a = std::min(A, a + Jmax * ArmModel::kT);
      v += a * ArmModel::kT;
      Vector7 qd = Vector7::Zero();
      qd(j) = v;
      arm.step_joint(qd);
      if (v > 1.05 * m.qdot_upper(j, arm.q()(j))) break;
    }
    EXPECT_GE(arm.report().count[kJointVelocity], 1);
    EXPECT_EQ(arm.report().first[kJointVelocity].index, j);
    EXPECT_EQ(arm.report().count[kJointAcceleration], 0);
    EXPECT_EQ(arm.report().count[kJointJerk], 0);
  }
  {  // position: start 1e-4 rad inside q_max of joint 1 and move out at 0.2 rad/s, ramped
    Vector7 q0 = mid(m);
    q0(0) = m.q_max[0] - 1e-4;
    ArmModel arm(m, CommandKind::kJoint, fp, q0);
    for (int k = 1; k <= 200; ++k) {
      Vector7 qd = Vector7::Zero();
      qd(0) = 0.2 * std::min(1.0, k / 100.0) * std::min(1.0, k / 100.0);
      arm.step_joint(qd);
    }
    EXPECT_GE(arm.report().count[kJointPosition], 1);
    EXPECT_EQ(arm.report().first[kJointPosition].index, 0);
  }
  {  // non-finite
    ArmModel arm(m, CommandKind::kCartesian, fp, mid(m));
    Vector6 V = Vector6::Zero();
    V(3) = std::numeric_limits<double>::quiet_NaN();
    arm.step_cartesian(V);
    EXPECT_EQ(arm.report().count[kNonFinite], 1);
    EXPECT_TRUE(arm.q().allFinite());
  }
}

// The FR3's bound shrinks toward the limit: 0.5 rad/s is fine mid-range, not 0.05 rad from q_max.
TEST(ArmModel, VelocityBoundFollowsTheModel) {
  const asee::RobotModel m = robot();
  for (bool near : {false, true}) {
    Vector7 q0 = mid(m);
    if (near) q0(0) = m.q_max[0] - 0.05;
    const double bound = m.qdot_upper(0, q0(0));
    ArmModel arm(m, CommandKind::kJoint, asee::asee2::flange_T_probe<double>(), q0);
    double v = 0;
    for (int k = 0; k < 300; ++k) {  // to 0.5 rad/s at 2.5 rad/s^2
      v = std::min(0.5, v + 2.5 * ArmModel::kT);
      Vector7 qd = Vector7::Zero();
      qd(0) = v;
      arm.step_joint(qd);
    }
    const bool expect = m.position_dependent_velocity && near;
    EXPECT_EQ(arm.report().count[kJointVelocity] > 0, expect) << "near " << near << " bound " << bound;
  }
}

TEST(ArmModel, SkinIsAOneNewtonPerMillimetreSpring) {
  SkinPlane s;
  s.point = Eigen::Vector3d(0.5, 0.0, 0.2);
  s.normal_in = Eigen::Vector3d(0, 0, -1);
  EXPECT_EQ(s.force(Eigen::Vector3d(0.5, 0.1, 0.21)), 0.0);
  EXPECT_NEAR(s.force(Eigen::Vector3d(0.4, 0.0, 0.197)), 3.0, 1e-9);
  EXPECT_NEAR(s.depth_along(Eigen::Vector3d(0.5, 0, 0.4), Eigen::Vector3d(0, 0, -1)), 0.2, 1e-12);
  EXPECT_TRUE(std::isnan(s.depth_along(Eigen::Vector3d(0.5, 0, 0.4), Eigen::Vector3d(0, 0, 1))));
}

}  // namespace
