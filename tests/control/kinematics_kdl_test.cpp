// SPDX-License-Identifier: MIT
// The library's arm descriptions (robot/robot_model.hpp) against Orocos KDL on the makers' own
// descriptions (tests/support/kdl_arms.hpp): forward kinematics and the tip Jacobian of the
// Panda (Franka's DH table, KDL's DH_Craig1989), the FR3 (libfranka's fr3.urdf, read by
// urdfdom) and the KUKA LBR iiwa 14 R820 (its URDF's joint origins), with the A-SEE 2.0 probe
// and random tools; the iiwa's limits against its URDF's; and an arm of a user's own, given as
// joint origins, driven by the controller and the shaper without a line of the library changed.
#include <cstdio>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "asee/control/joint_space_shaper.hpp"
#include "asee/control/probe_controller.hpp"
#include "asee/core/asee2_rig.hpp"
#include "asee/robot/robot_model.hpp"
#include "asee/robot/serial_kinematics.hpp"
#include "support/kdl_arms.hpp"
#ifdef ASEE_HAVE_URDFDOM
#include "support/urdf_chain.hpp"
#endif

namespace {

using Iso = Eigen::Isometry3d;
using V7 = Eigen::Matrix<double, 7, 1>;
using J67 = Eigen::Matrix<double, 6, 7>;
using asee_test::kdl_arms::from_kdl;
using asee_test::kdl_arms::to_kdl;

Iso random_tool(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  Iso t = Iso::Identity();
  t.linear() = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
  t.translation() = 0.1 * Eigen::Vector3d(g(rng), g(rng), g(rng));
  return t;
}

V7 random_q(const asee::RobotModel& m, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  V7 q;
  for (int i = 0; i < 7; ++i) q(i) = m.q_min[i] + (m.q_max[i] - m.q_min[i]) * u(rng);
  return q;
}

/// The worst FK (position [m], rotation matrix entries [-]) and Jacobian differences between the
/// library's model m and the KDL chain `arm` (base to flange), over 500 random q in m's ranges,
/// each with the A-SEE 2.0 probe or a random tool.
struct Agreement {
  double fk = 0, jacobian = 0;
};
Agreement compare(const asee::RobotModel& m, const KDL::Chain& arm, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Agreement worst;
  for (int n = 0; n < 500; ++n) {
    const Iso tool = n % 2 ? random_tool(rng) : asee::asee2::flange_T_probe<double>();
    KDL::Chain c = arm;
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(tool)));
    EXPECT_EQ(c.getNrOfJoints(), 7u);
    KDL::ChainFkSolverPos_recursive fk(c);
    KDL::ChainJntToJacSolver jac(c);
    const V7 q = random_q(m, rng);
    KDL::JntArray qk(7);
    for (int i = 0; i < 7; ++i) qk(i) = q(i);
    KDL::Frame F;
    KDL::Jacobian Jk(7);
    fk.JntToCart(qk, F);
    jac.JntToJac(qk, Jk);
    const asee::SerialKinematics<double> lib(m.kinematics, tool);
    Iso T;
    J67 J;
    EXPECT_EQ(lib.jacobian(q, J, T), asee::Status::kOk);
    worst.fk = std::max(worst.fk, (T.matrix() - from_kdl(F).matrix()).cwiseAbs().maxCoeff());
    worst.jacobian = std::max(worst.jacobian, (J - Jk.data).cwiseAbs().maxCoeff());
  }
  return worst;
}

// Arm lengths are < 1.5 m and 7 joints deep: products of rounded cosines agree to ~1e-15 per
// entry; 1e-12 leaves room for the order of the products. The URDF's rpy are given to 1e-15.
constexpr double kTol = 1e-12;

TEST(KinematicsKdl, PandaMatchesFrankasDhTableInKdl) {
  const Agreement a = compare(asee::panda_model(), asee_test::kdl_arms::franka_chain(Iso::Identity()), 1);
  std::printf("panda vs KDL (FCI DH table): FK %.2e, Jacobian %.2e\n", a.fk, a.jacobian);
  EXPECT_LT(a.fk, kTol);
  EXPECT_LT(a.jacobian, kTol);
}

TEST(KinematicsKdl, Fr3MatchesLibfrankasUrdf) {
#if !defined(ASEE_HAVE_URDFDOM) || !defined(ASEE_FR3_URDF)
  GTEST_SKIP() << "needs urdfdom (liburdfdom-dev) and libfranka's fr3.urdf (ASEE_VENDOR_DIR)";
#else
  KDL::Chain arm;
  std::string error;
  ASSERT_TRUE(asee_test::urdf_chain(ASEE_FR3_URDF, "link0", "link8", arm, error)) << error;
  const Agreement a = compare(asee::fr3_model(), arm, 2);
  std::printf("fr3 vs KDL (libfranka's fr3.urdf, urdfdom): FK %.2e, Jacobian %.2e\n", a.fk, a.jacobian);
  EXPECT_LT(a.fk, kTol);
  EXPECT_LT(a.jacobian, kTol);
#endif
}

TEST(KinematicsKdl, Iiwa14MatchesItsUrdf) {
  const Agreement a = compare(asee::iiwa14_model(), asee_test::kdl_arms::iiwa14_chain(Iso::Identity()), 3);
  std::printf("iiwa14 vs KDL (its URDF's joint origins): FK %.2e, Jacobian %.2e\n", a.fk, a.jacobian);
  EXPECT_LT(a.fk, kTol);
  EXPECT_LT(a.jacobian, kTol);
  // The limits: positions and speeds from KUKA's specification, accelerations measured (the
  // URDF's drake:acceleration); the URDF writes the angles to 1e-11.
  const asee::RobotModel m = asee::iiwa14_model();
  for (int i = 0; i < 7; ++i) {
    const asee_test::kdl_arms::UrdfJoint& j = asee_test::kdl_arms::kIiwa14Urdf[i];
    EXPECT_NEAR(m.q_min[i], j.lower, 1e-10) << "joint " << i + 1;
    EXPECT_NEAR(m.q_max[i], j.upper, 1e-10) << "joint " << i + 1;
    EXPECT_NEAR(m.qdot_max[i], j.velocity, 1e-12) << "joint " << i + 1;
    EXPECT_EQ(m.qddot_max[i], j.acceleration) << "joint " << i + 1;
  }
}

// An arm of the user's own (docs/control.md, "Another arm"): joint origins taken from its URDF
// (here a made-up 7-DoF arm with joint axes not along any DH convention's), its limits, and
// nothing else. The library's FK and Jacobian agree with KDL on the same origins, and the
// controller and the 1 kHz shaper run with it.
asee::RobotModel my_arm() {
  asee::RobotModel m;
  m.name = "my_arm";
  std::mt19937_64 rng(7);
  for (int i = 0; i < 8; ++i) {
    const Iso o = random_tool(rng);  // a rotation and up to ~0.3 m: any URDF origin
    m.kinematics.origin[i].R = o.linear();
    m.kinematics.origin[i].p = 2.0 * o.translation();
  }
  for (int i = 0; i < 7; ++i) {
    m.q_min[i] = -2.5;
    m.q_max[i] = 2.5;
    m.qdot_max[i] = 1.5;
    m.qddot_max[i] = 8.0;
    m.qdddot_max[i] = 4000.0;
  }
  m.cartesian = {1.0, 5.0, 2500.0, 2.0, 10.0, 5000.0};
  return m;
}

TEST(KinematicsKdl, AUsersOwnArmNeedsNoLibraryChange) {
  const asee::RobotModel m = my_arm();
  ASSERT_EQ(asee::validate(m), "");
  KDL::Chain arm;
  for (int i = 0; i < 7; ++i) {
    Iso o = Iso::Identity();
    o.linear() = m.kinematics.origin[i].R;
    o.translation() = m.kinematics.origin[i].p;
    arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(o)));
    arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ)));
  }
  Iso flange = Iso::Identity();
  flange.linear() = m.kinematics.origin[7].R;
  flange.translation() = m.kinematics.origin[7].p;
  arm.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(flange)));
  const Agreement a = compare(m, arm, 4);
  EXPECT_LT(a.fk, kTol);
  EXPECT_LT(a.jacobian, kTol);

  asee::ProbeControllerSettings<double> c;
  c.robot = m;
  c.flange_T_probe = asee::asee2::flange_T_probe<double>();
  c.force.d_threshold = asee::asee2::cam1_T_probe<double>().translation().z();
  c.path = asee::CommandPath::kJointVelocity;
  ASSERT_EQ(asee::validate(c), "");
  asee::ProbeController<double> ctrl;
  ASSERT_EQ(ctrl.configure(c), asee::Status::kOk);
  asee::JointSpaceShaper<double> shaper;
  ASSERT_EQ(shaper.configure(c, asee::JointShaperSettings{}), asee::Status::kOk);
  asee::ControlInput<double> in;
  in.q << 0.3, -0.4, 0.5, -0.6, 0.7, -0.8, 0.9;
  in.normal_probe = Eigen::Vector3d(0.1, -0.05, 1.0).normalized();
  in.normal_valid = true;
  in.near_dz = 0.3;
  in.normal_time = 0.0;
  in.force_z = 0.0;
  in.force_time = 0.0;
  in.dt = 1.0 / 30;
  asee::ControlOutput<double> out;
  const asee::Status st = ctrl.update(in, out);
  EXPECT_TRUE(out.tip_twist_base.allFinite() && out.qdot.allFinite()) << asee::to_string(st);
  // Its Jacobian maps the controller's joint velocities to its tip twist.
  J67 J;
  Iso T;
  ctrl.kinematics().jacobian(in.q, J, T);
  EXPECT_LT((J * out.qdot - out.tip_twist_base).norm(), 1e-9 * (1 + out.tip_twist_base.norm()));
  shaper.set_target_tip_twist(out.tip_twist_base);
  asee::JointShaperOutput so;
  EXPECT_EQ(shaper.step(in.q, so), asee::Status::kOk);
  EXPECT_TRUE(so.qdot.allFinite());
  for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(so.qdot(i)), m.qdot_max[i]);
}

}  // namespace
