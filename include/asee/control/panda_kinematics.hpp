// SPDX-License-Identifier: MIT
// Franka Emika Panda kinematics: forward kinematics to the probe tip, the 6x7 geometric
// Jacobian (linear first), joint limits, and a configurable flange_T_probe.
// Parameters: Franka's published modified (Craig) DH table, "Robot and interface
// specifications" of the FCI documentation; the Jacobian feeds eq. (5) of the paper.
#pragma once

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "asee/core/constants.hpp"
#include "asee/core/status.hpp"

namespace asee {

/// Franka Panda constants (FCI docs, Panda). Modified DH, joint i:
///   i_minus_1_T_i = RotX(alpha_i) TransX(a_i) RotZ(q_i) TransZ(d_i);  flange = TransZ(0.107).
template <class Scalar>
struct PandaParameters {
  static constexpr int kDof = 7;
  /// a_i [m]
  static constexpr Scalar a[7] = {Scalar(0), Scalar(0), Scalar(0), Scalar(0.0825), Scalar(-0.0825), Scalar(0),
                                  Scalar(0.088)};
  /// d_i [m]
  static constexpr Scalar d[7] = {Scalar(0.333), Scalar(0), Scalar(0.316), Scalar(0), Scalar(0.384), Scalar(0),
                                  Scalar(0)};
  /// alpha_i [rad]
  static constexpr Scalar alpha[7] = {Scalar(0),           -kPi<Scalar> / 2, kPi<Scalar> / 2, kPi<Scalar> / 2,
                                      -kPi<Scalar> / 2, kPi<Scalar> / 2,  kPi<Scalar> / 2};
  /// cos(alpha_i), sin(alpha_i), exact (alpha_i is 0 or +-pi/2).
  static constexpr Scalar cos_alpha[7] = {Scalar(1), Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(0), Scalar(0)};
  static constexpr Scalar sin_alpha[7] = {Scalar(0), Scalar(-1), Scalar(1), Scalar(1), Scalar(-1), Scalar(1), Scalar(1)};
  /// Flange offset along joint-7 z [m].
  static constexpr Scalar flange_d = Scalar(0.107);
  /// Joint limits q_min, q_max [rad] (Panda datasheet).
  static constexpr Scalar q_min[7] = {Scalar(-2.8973), Scalar(-1.7628), Scalar(-2.8973), Scalar(-3.0718),
                                      Scalar(-2.8973), Scalar(-0.0175), Scalar(-2.8973)};
  static constexpr Scalar q_max[7] = {Scalar(2.8973), Scalar(1.7628),  Scalar(2.8973), Scalar(-0.0698),
                                      Scalar(2.8973), Scalar(3.7525), Scalar(2.8973)};
  /// Joint speed limits |q_dot| <= qdot_max [rad/s] (Panda datasheet).
  static constexpr Scalar qdot_max[7] = {Scalar(2.1750), Scalar(2.1750), Scalar(2.1750), Scalar(2.1750),
                                         Scalar(2.6100), Scalar(2.6100), Scalar(2.6100)};
};

/// Panda kinematics to the probe tip: base_T_probe = base_T_flange(q) * flange_T_probe.
/// flange_T_probe defaults to identity (probe tip at the flange); set it to the mounted
/// A-SEE probe's calibrated pose (probe z along the probe axis, into the body).
template <class Scalar>
class PandaKinematics {
 public:
  using Params = PandaParameters<Scalar>;
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  using Jacobian = Eigen::Matrix<Scalar, 6, 7>;
  using Iso = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

  PandaKinematics() : flange_T_probe_(Iso::Identity()) {}
  explicit PandaKinematics(const Iso& flange_T_probe) : flange_T_probe_(flange_T_probe) {}

  const Iso& flange_T_probe() const { return flange_T_probe_; }
  void set_flange_T_probe(const Iso& t) { flange_T_probe_ = t; }

  /// base_T_flange (frame after the 0.107 m flange offset) at q [rad].
  Status forward_flange(const Vector7& q, Iso& base_T_flange) const {
    base_T_flange.setIdentity();
    if (!q.allFinite()) return Status::kNonFiniteInput;
    Iso t = Iso::Identity();
    for (int i = 0; i < 7; ++i) t = t * joint_transform(i, q(i));
    t.translate(Eigen::Matrix<Scalar, 3, 1>(0, 0, Params::flange_d));
    base_T_flange = t;
    return Status::kOk;
  }

  /// base_T_probe at q [rad].
  Status forward(const Vector7& q, Iso& base_T_probe) const {
    Iso f;
    const Status s = forward_flange(q, f);
    base_T_probe = s == Status::kOk ? Iso(f * flange_T_probe_) : Iso::Identity();
    return s;
  }

  /// Geometric Jacobian of the probe tip in the base frame, linear first:
  ///   [p_dot; omega] = J q_dot,  column i = [z_i x (p_tip - o_i); z_i]
  /// with o_i, z_i the origin and z axis of joint frame i in the base frame ([m/rad], [-]).
  /// This is the velocity of the tip point (libfranka's O_dP_EE form), not the space twist.
  /// Also writes base_T_probe.
  Status jacobian(const Vector7& q, Jacobian& J, Iso& base_T_probe) const {
    J.setZero();
    base_T_probe.setIdentity();
    if (!q.allFinite()) return Status::kNonFiniteInput;
    Eigen::Matrix<Scalar, 3, 7> o, z;
    Iso t = Iso::Identity();
    for (int i = 0; i < 7; ++i) {
      t = t * joint_transform(i, q(i));
      o.col(i) = t.translation();
      z.col(i) = t.linear().col(2);
    }
    t.translate(Eigen::Matrix<Scalar, 3, 1>(0, 0, Params::flange_d));
    base_T_probe = t * flange_T_probe_;
    const Eigen::Matrix<Scalar, 3, 1> p = base_T_probe.translation();
    for (int i = 0; i < 7; ++i) {
      J.template block<3, 1>(0, i) = z.col(i).cross(p - o.col(i));
      J.template block<3, 1>(3, i) = z.col(i);
    }
    return Status::kOk;
  }

  /// Space Jacobian, linear first: V_s = J_s q_dot with V_s the space twist of eq. (6).
  /// J_s = [I [p]; 0 I] J_tip, p = tip position in base.
  static Jacobian space_jacobian(const Jacobian& J_tip, const Iso& base_T_probe) {
    const Eigen::Matrix<Scalar, 3, 1> p = base_T_probe.translation();
    Jacobian Js = J_tip;
    for (int i = 0; i < 7; ++i)
      Js.template block<3, 1>(0, i) += p.cross(J_tip.template block<3, 1>(3, i).eval());
    return Js;
  }

  /// True when q_min <= q <= q_max for every joint (and q finite).
  static bool within_limits(const Vector7& q) {
    for (int i = 0; i < 7; ++i)
      if (!(q(i) >= Params::q_min[i] && q(i) <= Params::q_max[i])) return false;
    return true;
  }

 private:
  static Iso joint_transform(int i, Scalar qi) {
    using std::cos;
    using std::sin;
    // RotX(alpha) TransX(a) RotZ(q) TransZ(d), modified DH
    const Scalar ca = Params::cos_alpha[i], sa = Params::sin_alpha[i];
    const Scalar cq = cos(qi), sq = sin(qi);
    Iso t;
    t.matrix() << cq, -sq, 0, Params::a[i],  //
        sq * ca, cq * ca, -sa, -sa * Params::d[i],  //
        sq * sa, cq * sa, ca, ca * Params::d[i],  //
        0, 0, 0, 1;
    return t;
  }

  Iso flange_T_probe_;
};

}  // namespace asee
