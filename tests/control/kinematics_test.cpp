// SPDX-License-Identifier: MIT
// Twists (eq. (6)), pseudoinverse (eq. (5)) and the kinematics of an arm description (the
// Franka's table): laws, finite differences, hand-derived poses. Against KDL and the arms'
// own URDFs: kinematics_kdl_test.cpp.
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "asee/control/controller_settings.hpp"
#include "asee/control/pseudoinverse.hpp"
#include "asee/control/twist.hpp"
#include "asee/core/constants.hpp"
#include "asee/robot/robot_model.hpp"
#include "asee/robot/serial_kinematics.hpp"
#include "control/test_util.hpp"

namespace {

using asee::Status;
using asee_test::rng_for;
using asee_test::seed_count;
using Iso = Eigen::Isometry3d;
using V6 = Eigen::Matrix<double, 6, 1>;
using V7 = Eigen::Matrix<double, 7, 1>;
using J67 = Eigen::Matrix<double, 6, 7>;
using Kin = asee::SerialKinematics<double>;

/// The Franka's arm with the tool flange_T_probe.
Kin franka(const Iso& flange_T_probe = Iso::Identity()) { return Kin(asee::franka_kinematics(), flange_T_probe); }

Iso random_pose(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Iso t = Iso::Identity();
  t.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  t.translation() = Eigen::Vector3d(g(rng), g(rng), g(rng)) * 0.5;
  return t;
}

V6 random_twist(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  V6 v;
  for (int i = 0; i < 6; ++i) v(i) = g(rng);
  return v;
}

V7 random_q(std::mt19937_64& rng) {
  V7 q;
  const asee::RobotModel m = asee::panda_model();
  for (int i = 0; i < 7; ++i) q(i) = std::uniform_real_distribution<double>(m.q_min[i], m.q_max[i])(rng);
  return q;
}

// ---- twists, eq. (6) --------------------------------------------------------------------

TEST(Twist, SpaceIsAdjointTimesBodyAndBack) {
  const int n = seed_count(200);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(10, i);
    const Iso T = random_pose(rng);
    const V6 vb = random_twist(rng);
    const V6 vs = asee::body_to_space(T, vb);
    EXPECT_LT((vs - asee::adjoint(T) * vb).norm(), 1e-12) << "case " << i;
    EXPECT_LT((asee::space_to_body(T, vs) - vb).norm(), 1e-12) << "case " << i;
    EXPECT_LT((asee::adjoint<double>(T.inverse()) * vs - vb).norm(), 1e-12) << "case " << i;
    // Ad of a product is the product of the Ads.
    const Iso T2 = random_pose(rng);
    EXPECT_LT((asee::adjoint<double>(T * T2) - asee::adjoint(T) * asee::adjoint(T2)).norm(), 1e-12);
  }
}

// Fails if the twist order were [omega; v]: a pure body translation has no space rotation,
// and a pure body rotation about the probe z at p != 0 moves the base origin point by p x w.
TEST(Twist, LinearFirstOrder) {
  Iso T = Iso::Identity();
  T.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.4, -0.2, 0.5);
  V6 vb = V6::Zero();
  vb(2) = 0.01;  // v_tz
  const V6 vs = asee::body_to_space(T, vb);
  EXPECT_LT(vs.tail<3>().norm(), 1e-15);
  EXPECT_LT((vs.head<3>() - T.linear() * Eigen::Vector3d(0, 0, 0.01)).norm(), 1e-15);
  V6 wb = V6::Zero();
  wb(5) = 0.3;  // omega_nz
  const V6 ws = asee::body_to_space(T, wb);
  const Eigen::Vector3d w = T.linear() * Eigen::Vector3d(0, 0, 0.3);
  EXPECT_LT((ws.tail<3>() - w).norm(), 1e-15);
  EXPECT_LT((ws.head<3>() - T.translation().cross(w)).norm(), 1e-15);
  const V6 wt = asee::body_to_tip_base(T, wb);
  EXPECT_LT(wt.head<3>().norm(), 1e-15);  // the tip itself does not move
}

// ---- pseudoinverse, eq. (5) -------------------------------------------------------------

TEST(Pseudoinverse, PenroseIdentitiesFullRankAndRankDeficient) {
  const int n = seed_count(200);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(11, i);
    std::normal_distribution<double> g(0, 1);
    J67 J;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 7; ++c) J(r, c) = g(rng);
    Eigen::Matrix<double, 7, 6> Jp;
    ASSERT_EQ(asee::pseudoinverse(J, Jp), Status::kOk);
    const double tol = 1e-9 * (1.0 + J.norm() * Jp.norm());
    EXPECT_LT((J * Jp * J - J).norm(), tol * J.norm()) << "case " << i << "\nJ=\n" << J;
    EXPECT_LT((Jp * J * Jp - Jp).norm(), tol * Jp.norm()) << "case " << i;
    EXPECT_LT((J * Jp - Eigen::Matrix<double, 6, 6>::Identity()).norm(), tol) << "case " << i;
    EXPECT_LT(((J * Jp).transpose() - J * Jp).norm(), tol);
    EXPECT_LT(((Jp * J).transpose() - Jp * J).norm(), tol);
    // A well-conditioned J: the damped inverse is the exact one.
    Eigen::Matrix<double, 7, 6> Jd;
    double smin = 0;
    const Status sd = asee::damped_pseudoinverse(J, Jd, asee::PseudoinverseSettings{}, &smin);
    if (smin >= asee::PseudoinverseSettings{}.singular_threshold) {
      EXPECT_EQ(sd, Status::kOk);
      EXPECT_LT((Jd - Jp).norm(), tol * Jp.norm());
    }
    // Rank 4: J = A B.
    Eigen::Matrix<double, 6, 4> A;
    Eigen::Matrix<double, 4, 7> B;
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 4; ++c) A(r, c) = g(rng);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 7; ++c) B(r, c) = g(rng);
    const J67 Jr = A * B;
    ASSERT_EQ(asee::pseudoinverse(Jr, Jp), Status::kOk);
    const double tr = 1e-7 * (1.0 + Jr.norm() * Jp.norm());
    EXPECT_LT((Jr * Jp * Jr - Jr).norm(), tr * Jr.norm()) << "rank-4 case " << i;
    EXPECT_LT((Jp * Jr * Jp - Jp).norm(), tr * Jp.norm()) << "rank-4 case " << i;
  }
}

TEST(Pseudoinverse, DampedNearSingularIsFiniteAndFlagged) {
  V7 q = V7::Zero();  // Panda at q = 0: joints 1, 3, 5, 7 share a vertical plane; singular
  J67 J;
  Iso T;
  franka().jacobian(q, J, T);
  Eigen::Matrix<double, 7, 6> Jd;
  double smin = -1;
  EXPECT_EQ(asee::damped_pseudoinverse(J, Jd, asee::PseudoinverseSettings{}, &smin), Status::kNearSingular);
  EXPECT_LT(smin, 1e-6);  // sigma_min from sqrt(eig(J J^T)): resolution ~sqrt(eps) sigma_max
  EXPECT_TRUE(Jd.allFinite());
  // Damped: the norm of q_dot stays bounded for a unit twist.
  EXPECT_LT((Jd * V6::Ones()).norm(), 1e3);
  J67 bad = J;
  bad(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(asee::damped_pseudoinverse(bad, Jd), Status::kNonFiniteInput);
  EXPECT_EQ(Jd.norm(), 0.0);
}

// ---- the Franka's kinematics --------------------------------------------------------------

// By hand: at q = 0 every joint angle is zero; RotX(-pi/2) RotX(pi/2) cancel (joints 2, 3),
// as do joints 4, 5, so the offsets a4 = +0.0825, a5 = -0.0825 cancel in x and the d's stack
// up: z = 0.333 + 0.316 + 0.384 = 1.033. Joints 6, 7 add RotX(pi/2) twice = RotX(pi), then
// a7 = 0.088 along x and the flange 0.107 along the (now downward) z:
// p = (0.088, 0, 1.033 - 0.107 = 0.926), R = RotX(pi) = diag(1, -1, -1).
TEST(FrankaKinematics, ForwardAtZero) {
  Iso T;
  ASSERT_EQ(franka().forward(V7::Zero(), T), Status::kOk);
  EXPECT_LT((T.translation() - Eigen::Vector3d(0.088, 0, 0.926)).norm(), 1e-12) << T.translation().transpose();
  EXPECT_LT((T.linear() - Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()).norm(), 1e-12) << T.linear();
}

// By hand at the "ready" pose q = {0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4}: q1 = q3 = q5 = 0 keeps
// the arm in the x-z plane. At q = 0 the axes of joints 2, 4, 6 are +y, -y, -y (from the
// alpha's), so a rotation of the later links about +y accumulates b = q2 - q4 - q6:
// after joint 2 b = -pi/4, after joint 4 b = +pi/2, after joint 6 b = 0. With
// Ry(b)(x, z) = (x cos b + z sin b, -x sin b + z cos b) and the q = 0 link vectors
// (0.0825, 0.316) [j2 -> j4], (-0.0825, 0.384) [j4 -> j6], (0.088, -0.107) [j6 -> flange]:
//   x = (0.0825 - 0.316)/sqrt(2) + 0.384 + 0.088,  z = 0.333 + (0.0825 + 0.316)/sqrt(2) + 0.0825 - 0.107
// i.e. p = (0.30689, 0, 0.59028) (Franka's documented ready flange pose), and
// R = RotX(pi) RotZ(q7 = pi/4) since the pitches cancel and joint 7 turns about its own z.
TEST(FrankaKinematics, ForwardAtReadyPose) {
  const double pi = asee::kPi<double>, s2 = std::sqrt(2.0);
  V7 q;
  q << 0, -pi / 4, 0, -3 * pi / 4, 0, pi / 2, pi / 4;
  Iso T;
  ASSERT_EQ(franka().forward(q, T), Status::kOk);
  const Eigen::Vector3d p((0.0825 - 0.316) / s2 + 0.384 + 0.088, 0, 0.333 + (0.0825 + 0.316) / s2 + 0.0825 - 0.107);
  EXPECT_LT((T.translation() - p).norm(), 1e-12) << T.translation().transpose();
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(pi, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(pi / 4, Eigen::Vector3d::UnitZ())).toRotationMatrix();
  EXPECT_LT((T.linear() - R).norm(), 1e-12) << T.linear();
}

TEST(FrankaKinematics, FlangeToProbeIsApplied) {
  Iso fp = Iso::Identity();
  fp.translation() = Eigen::Vector3d(0.01, -0.02, 0.15);
  fp.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto rng = rng_for(12, 0);
  const V7 q = random_q(rng);
  Iso tf, tp;
  franka().forward_flange(q, tf);
  franka(fp).forward(q, tp);
  EXPECT_LT((tp.matrix() - (tf * fp).matrix()).norm(), 1e-12);
}

// Columns of J against central differences of FK (step 1e-7): linear part from the tip
// position, angular part from log(R(q + h e_i) R(q - h e_i)^T) / 2h. Tolerance 1e-6 covers the
// O(eps/h) rounding of the difference.
TEST(FrankaKinematics, JacobianMatchesFiniteDifferences) {
  const int n = seed_count(100);
  const double h = 1e-7;
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(13, i);
    const V7 q = random_q(rng);
    Iso fp = random_pose(rng);
    fp.translation() *= 0.4;
    const Kin kin = franka(i % 2 ? fp : Iso::Identity());
    J67 J;
    Iso T;
    ASSERT_EQ(kin.jacobian(q, J, T), Status::kOk);
    Iso T0;
    kin.forward(q, T0);
    EXPECT_LT((T.matrix() - T0.matrix()).norm(), 1e-14);
    for (int c = 0; c < 7; ++c) {
      V7 qp = q, qm = q;
      qp(c) += h;
      qm(c) -= h;
      Iso Tp, Tm;
      kin.forward(qp, Tp);
      kin.forward(qm, Tm);
      const Eigen::Vector3d dv = (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::AngleAxisd aa(Eigen::Matrix3d(Tp.linear() * Tm.linear().transpose()));
      const Eigen::Vector3d dw = aa.axis() * aa.angle() / (2 * h);
      EXPECT_LT((J.block<3, 1>(0, c) - dv).norm(), 1e-6) << "case " << i << " column " << c << " q=" << q.transpose();
      EXPECT_LT((J.block<3, 1>(3, c) - dw).norm(), 1e-6) << "case " << i << " column " << c << " q=" << q.transpose();
    }
  }
}

// End to end order check: q_dot = J_s^+ (Ad V_b) for a pure body translation along probe z
// moves the tip along probe z and does not rotate it; a swapped [omega; v] anywhere in the
// chain would rotate the probe instead.
TEST(FrankaKinematics, BodyTwistThroughSpaceJacobianMovesTheTip) {
  const int n = seed_count(50);
  for (int i = 0; i < n; ++i) {
    auto rng = rng_for(14, i);
    const V7 q = random_q(rng);
    Iso fp = Iso::Identity();
    fp.translation() = Eigen::Vector3d(0, 0, 0.2);
    const Kin kin = franka(fp);
    J67 J;
    Iso T;
    kin.jacobian(q, J, T);
    const J67 Js = Kin::space_jacobian(J, T);
    Eigen::Matrix<double, 7, 6> Jp;
    if (asee::pseudoinverse(Js, Jp) != Status::kOk) continue;
    if ((Js * Jp - Eigen::Matrix<double, 6, 6>::Identity()).norm() > 1e-6) continue;  // singular draw
    for (int axis = 0; axis < 6; ++axis) {
      V6 vb = V6::Zero();
      vb(axis) = 1.0;
      const V7 qdot = Jp * asee::body_to_space(T, vb);
      const double h = 1e-6;
      Iso Tp, Tm;
      kin.forward(V7(q + h * qdot), Tp);
      kin.forward(V7(q - h * qdot), Tm);
      // Body velocity from the motion: T^-1 dT/dt.
      const Eigen::Vector3d v_body = T.linear().transpose() * (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::AngleAxisd aa(Eigen::Matrix3d(Tm.linear().transpose() * Tp.linear()));
      const Eigen::Vector3d w_body = aa.axis() * aa.angle() / (2 * h);
      V6 got;
      got << v_body, w_body;
      EXPECT_LT((got - vb).norm(), 1e-5) << "case " << i << " axis " << axis << " got " << got.transpose();
    }
  }
}

// Every built-in arm passes validate(RobotModel); a broken one is refused with a line that
// names what is wrong, and so is a controller configured with it.
TEST(RobotModel, BuiltInArmsAreValidAndBrokenOnesAreNamed) {
  for (const char* name : {"panda", "fr3", "iiwa14"}) {
    asee::RobotModel m;
    ASSERT_TRUE(asee::find_robot_model(name, m)) << name;
    EXPECT_STREQ(m.name, name);
    EXPECT_EQ(asee::validate(m), "") << name;
  }
  asee::RobotModel m = asee::panda_model();
  EXPECT_FALSE(asee::find_robot_model("ur5", m));
  EXPECT_STREQ(m.name, "panda");  // unchanged
  EXPECT_FALSE(asee::find_robot_model(nullptr, m));
  const auto refused = [](asee::RobotModel b, const char* what) {
    const std::string why = asee::validate(b);
    EXPECT_NE(why.find(what), std::string::npos) << "got: " << why;
    EXPECT_EQ(why.find('\n'), std::string::npos);
    asee::ProbeControllerSettings<double> c;
    c.robot = b;
    EXPECT_EQ(asee::validate(c), why);
  };
  asee::RobotModel b = asee::panda_model();
  b.q_min[3] = b.q_max[3];
  refused(b, "joint 4 needs finite q_min < q_max");
  b = asee::panda_model();
  b.qddot_max[6] = 0;
  refused(b, "joint 7 needs positive finite speed");
  b = asee::panda_model();
  b.kinematics.origin[2].R(0, 1) = 0.5;
  refused(b, "not a rotation");
  b = asee::panda_model();
  b.kinematics.origin[7].p.x() = std::numeric_limits<double>::quiet_NaN();
  refused(b, "not finite");
  b = asee::panda_model();
  b.cartesian.max_rot_jerk = -1;
  refused(b, "Cartesian limits");
  b = asee::panda_model();
  b.name = "";
  refused(b, "needs a name");
}

TEST(FrankaKinematics, NonFiniteJointsAreRefused) {
  V7 q = V7::Zero();
  q(0) = std::numeric_limits<double>::quiet_NaN();
  Iso T;
  J67 J;
  EXPECT_EQ(franka().forward(q, T), Status::kNonFiniteInput);
  EXPECT_EQ(franka().jacobian(q, J, T), Status::kNonFiniteInput);
  EXPECT_EQ(J.norm(), 0.0);
}

TEST(FrankaKinematics, FloatAgreesWithDouble) {
  auto rng = rng_for(15, 0);
  const V7 q = random_q(rng);
  Eigen::Isometry3f Tf;
  Iso Td;
  asee::SerialKinematics<float>(asee::franka_kinematics()).forward(q.cast<float>(), Tf);
  franka().forward(q, Td);
  EXPECT_LT((Tf.matrix().cast<double>() - Td.matrix()).norm(), 1e-5);
}

}  // namespace
