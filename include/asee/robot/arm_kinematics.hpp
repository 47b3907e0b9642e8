// SPDX-License-Identifier: MIT
// The kinematics of a 7-DoF serial arm with revolute joints, as data: a fixed transform before
// each joint, a rotation about that joint's z axis, and the flange after the last one,
//   base_T_flange(q) = O_0 RotZ(q_1) O_1 RotZ(q_2) ... O_6 RotZ(q_7) O_7.
// Both Denavit-Hartenberg conventions, and a URDF whose joint axes are z, map onto it; the
// tool (flange_T_probe) is the rig's and comes after the flange. The controller, the joint
// guard and the 1 kHz shaper read nothing else about the arm's geometry; its Jacobian feeds
// eq. (5) of the paper.
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

#include "asee/core/rigid_motion.hpp"

namespace asee {

/// A rigid transform a_T_b as rotation and translation: x_a = R x_b + p [-], [m].
struct FixedTransform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

/// One Denavit-Hartenberg row: link length a [m], offset d [m], twist alpha [rad], and the
/// joint angle theta [rad] at q = 0 (joint angle = q + theta).
struct DhRow {
  double a = 0;
  double d = 0;
  double alpha = 0;
  double theta = 0;
};

enum class DhConvention {
  /// Craig's modified DH: i-1_T_i = RotX(alpha) TransX(a) RotZ(theta + q) TransZ(d) (Franka).
  kModified,
  /// Classic DH: i-1_T_i = RotZ(theta + q) TransZ(d) TransX(a) RotX(alpha) (KUKA LBR iiwa).
  kStandard,
};

/// origin[i] (i < 7) is the fixed transform in front of joint i+1, origin[7] the one from the
/// last joint's frame to the flange.
struct ArmKinematics {
  std::array<FixedTransform, 8> origin{};
};

namespace detail {

inline FixedTransform compose(const FixedTransform& a, const FixedTransform& b) {
  return FixedTransform{a.R * b.R, a.R * b.p + a.p};
}
inline FixedTransform rot_x(double t) {
  FixedTransform f;
  f.R << 1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t);
  return f;
}
inline FixedTransform rot_z(double t) {
  FixedTransform f;
  f.R << std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1;
  return f;
}
inline FixedTransform trans(double x, double y, double z) {
  FixedTransform f;
  f.p = Eigen::Vector3d(x, y, z);
  return f;
}

}  // namespace detail

/// The arm of a DH table, its last joint's frame to the flange `last_T_flange`.
///   modified: RotX(a) TransX(a) RotZ(th) TransZ(d) RotZ(q) for each row (TransZ commutes with
///             RotZ(q)), so row i is origin[i];
///   standard: RotZ(q) RotZ(th) TransZ(d) TransX(a) RotX(alpha): row i is the front of
///             origin[i+1], origin[0] is the identity.
inline ArmKinematics dh_kinematics(DhConvention convention, const std::array<DhRow, 7>& rows,
                                   const FixedTransform& last_T_flange = FixedTransform{}) {
  using namespace detail;
  ArmKinematics k;
  if (convention == DhConvention::kModified) {
    for (int i = 0; i < 7; ++i) {
      const DhRow& r = rows[i];
      k.origin[i] = compose(compose(rot_x(r.alpha), trans(r.a, 0, 0)), compose(rot_z(r.theta), trans(0, 0, r.d)));
    }
    k.origin[7] = last_T_flange;
  } else {
    for (int i = 0; i < 7; ++i) {
      const DhRow& r = rows[i];
      const FixedTransform row = compose(compose(rot_z(r.theta), trans(0, 0, r.d)), compose(trans(r.a, 0, 0), rot_x(r.alpha)));
      k.origin[i + 1] = i < 6 ? row : compose(row, last_T_flange);
    }
  }
  return k;
}

/// "" when every origin is finite and its R a rotation (to 1e-9), else what is wrong.
inline const char* kinematics_problem(const ArmKinematics& k) {
  for (const FixedTransform& o : k.origin) {
    if (!(o.R.allFinite() && o.p.allFinite())) return "a kinematics origin is not finite";
    if (!(orthonormal_deviation(o.R) < 1e-9 && std::fabs(o.R.determinant() - 1.0) < 1e-9))
      return "a kinematics origin's R is not a rotation";
  }
  return "";
}

}  // namespace asee
