// SPDX-License-Identifier: MIT
// The arms as Orocos KDL chains, written out from their makers' own descriptions and built
// with KDL's own frames, independent of the library's tables and kinematics:
//   Franka (Panda, FR3): the FCI documentation's modified DH table, KDL::Frame::DH_Craig1989;
//   KUKA LBR iiwa 14 R820: the joint origins (xyz, rpy) and limits of its CAD-derived URDF
//     (iiwa_stack's iiwa14.xacro, as Drake ships it: iiwa14_no_collision.urdf), KDL::Rotation::RPY.
// libfranka's own fr3.urdf is read by urdf_chain.hpp where urdfdom is at hand.
#pragma once

#include <array>
#include <cmath>
#include <cstring>

#include <Eigen/Geometry>
#include <kdl/chain.hpp>
#include <kdl/frames.hpp>

namespace asee_test::kdl_arms {

constexpr double kPi = 3.14159265358979323846;

inline KDL::Frame to_kdl(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(T.translation().x(), T.translation().y(), T.translation().z()));
}

inline Eigen::Isometry3d from_kdl(const KDL::Frame& F) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = F.M(r, c);
    T.translation()(r) = F.p(r);
  }
  return T;
}

/// One row of Franka's modified (Craig) DH table: joint i frame from joint i-1 frame is
/// RotX(alpha) TransX(a) RotZ(theta) TransZ(d). Franka FCI documentation, "Robot and interface
/// specifications", Denavit-Hartenberg parameters (Panda; FR3 uses the same table).
struct DhRow {
  double a;      ///< [m]
  double d;      ///< [m]
  double alpha;  ///< [rad]
};
/// Joints 1..7, then the flange (theta = 0).
constexpr std::array<DhRow, 8> kFrankaDh = {{
    {0.0, 0.333, 0.0},
    {0.0, 0.0, -kPi / 2},
    {0.0, 0.316, kPi / 2},
    {0.0825, 0.0, kPi / 2},
    {-0.0825, 0.384, -kPi / 2},
    {0.0, 0.0, kPi / 2},
    {0.088, 0.0, kPi / 2},
    {0.0, 0.107, 0.0},
}};

/// The Franka as a KDL chain, base to tip. KDL's segment is "joint at the root, then f_tip", so
/// each DH row becomes a fixed segment RotX(alpha) TransX(a) and a revolute-z segment with
/// f_tip = TransZ(d); the flange row and flange_T_tip are fixed segments at the end.
inline KDL::Chain franka_chain(const Eigen::Isometry3d& flange_T_tip) {
  KDL::Chain c;
  for (int i = 0; i < 8; ++i) {
    const DhRow& r = kFrankaDh[i];
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame::DH_Craig1989(r.a, r.alpha, 0.0, 0.0)));
    const KDL::Joint j = i < 7 ? KDL::Joint(KDL::Joint::RotZ) : KDL::Joint(KDL::Joint::None);
    c.addSegment(KDL::Segment(j, KDL::Frame(KDL::Vector(0.0, 0.0, r.d))));
  }
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(flange_T_tip)));
  return c;
}

/// One revolute joint of a URDF: its origin in the parent link (xyz [m], rpy [rad], the URDF's
/// fixed-axis roll-pitch-yaw), axis z, and its <limit> (lower, upper [rad], velocity [rad/s])
/// with Drake's drake:acceleration [rad/s^2].
struct UrdfJoint {
  double xyz[3];
  double rpy[3];
  double lower, upper, velocity, acceleration;
};
/// iiwa_joint_1 .. iiwa_joint_7 of iiwa14_no_collision.urdf (RobotLocomotion/drake,
/// manipulation/models/iiwa_description; from iiwa_stack, KUKA's CAD).
constexpr double kH = kPi / 2;
constexpr std::array<UrdfJoint, 7> kIiwa14Urdf = {{
    {{0, 0, 0.1575}, {0, 0, 0}, -2.96705972839, 2.96705972839, 1.4835298641951802, 8.57},
    {{0, 0, 0.2025}, {kH, 0, kPi}, -2.09439510239, 2.09439510239, 1.4835298641951802, 8.57},
    {{0, 0.2045, 0}, {kH, 0, kPi}, -2.96705972839, 2.96705972839, 1.7453292519943295, 8.74},
    {{0, 0, 0.2155}, {kH, 0, 0}, -2.09439510239, 2.09439510239, 1.3089969389957472, 11.36},
    {{0, 0.1845, 0}, {-kH, kPi, 0}, -2.96705972839, 2.96705972839, 2.2689280275926285, 12.23},
    {{0, 0, 0.2155}, {kH, 0, 0}, -2.09439510239, 2.09439510239, 2.356194490192345, 15.72},
    {{0, 0.081, 0}, {-kH, kPi, 0}, -3.05432619099, 3.05432619099, 2.356194490192345, 15.72},
}};
/// iiwa_link_7 to the flange (iiwa_link_ee_kuka: rpy pi pi pi, the identity) [m].
constexpr double kIiwa14FlangeZ = 0.045;

/// The iiwa 14 as a KDL chain from its URDF: per joint a fixed segment to the joint origin and a
/// revolute-z segment; then the flange and flange_T_tip.
inline KDL::Chain iiwa14_chain(const Eigen::Isometry3d& flange_T_tip) {
  KDL::Chain c;
  for (const UrdfJoint& j : kIiwa14Urdf) {
    const KDL::Frame origin(KDL::Rotation::RPY(j.rpy[0], j.rpy[1], j.rpy[2]), KDL::Vector(j.xyz[0], j.xyz[1], j.xyz[2]));
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), origin));
    c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::RotZ), KDL::Frame::Identity()));
  }
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(0, 0, kIiwa14FlangeZ))));
  c.addSegment(KDL::Segment(KDL::Joint(KDL::Joint::None), to_kdl(flange_T_tip)));
  return c;
}

/// The chain of the arm called `name` ("panda", "fr3": the Franka's; "iiwa14"); an empty chain
/// for any other name.
inline KDL::Chain chain_of(const char* name, const Eigen::Isometry3d& flange_T_tip) {
  if (std::strcmp(name, "panda") == 0 || std::strcmp(name, "fr3") == 0) return franka_chain(flange_T_tip);
  if (std::strcmp(name, "iiwa14") == 0) return iiwa14_chain(flange_T_tip);
  return KDL::Chain();
}

/// Joint 4 angle of the elbow singularity [rad]: the shoulder-to-wrist distance is extremal in
/// q4 there (the arm stretched, as seen from the shoulder). In joint 3's frame the shoulder is at
/// (0, 0, -d3) and the wrist at (a4 + a5 cos q4 - d5 sin q4, 0, a5 sin q4 + d5 cos q4); the
/// squared distance is const + 2 (d3 d5 + a4 a5) cos q4 + 2 (d3 a5 - a4 d5) sin q4, largest at
/// q4 = atan2(d3 a5 - a4 d5, d3 d5 + a4 a5). Franka: its two 0.0825 m offsets; the iiwa has none
/// (shoulder-elbow 0.42 m, elbow-wrist 0.40 m), so q4* = 0.
inline double elbow_singular_q4(const char* name) {
  if (std::strcmp(name, "iiwa14") == 0) return std::atan2(0.0, 0.42 * 0.40);
  const double d3 = kFrankaDh[2].d, a4 = kFrankaDh[3].a, a5 = kFrankaDh[4].a, d5 = kFrankaDh[4].d;
  return std::atan2(d3 * a5 - a4 * d5, d3 * d5 + a4 * a5);
}

}  // namespace asee_test::kdl_arms
