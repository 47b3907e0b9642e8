// SPDX-License-Identifier: MIT
// Forward kinematics to the probe tip and the 6x7 geometric Jacobian (linear first) of any arm
// described by an ArmKinematics (robot/arm_kinematics.hpp), with the rig's flange_T_probe.
// The Jacobian feeds eq. (5) of the paper; no allocation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "asee/core/status.hpp"
#include "asee/robot/arm_kinematics.hpp"

namespace asee {

/// base_T_probe = base_T_flange(q) * flange_T_probe. flange_T_probe defaults to identity (the
/// tip at the flange); set it to the mounted probe's calibrated pose (probe z along the probe
/// axis, into the body).
template <class Scalar>
class SerialKinematics {
 public:
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  using Jacobian = Eigen::Matrix<Scalar, 6, 7>;
  using Iso = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

  SerialKinematics() { flange_T_probe_.setIdentity(); }
  explicit SerialKinematics(const ArmKinematics& arm, const Iso& flange_T_probe = Iso::Identity()) {
    set_arm(arm);
    flange_T_probe_ = flange_T_probe;
  }

  void set_arm(const ArmKinematics& arm) {
    for (int i = 0; i < 8; ++i) {
      origin_[i].setIdentity();
      origin_[i].linear() = arm.origin[i].R.template cast<Scalar>();
      origin_[i].translation() = arm.origin[i].p.template cast<Scalar>();
    }
  }
  const Iso& flange_T_probe() const { return flange_T_probe_; }
  void set_flange_T_probe(const Iso& t) { flange_T_probe_ = t; }

  /// base_T_flange at q [rad].
  Status forward_flange(const Vector7& q, Iso& base_T_flange) const {
    base_T_flange.setIdentity();
    if (!q.allFinite()) return Status::kNonFiniteInput;
    Iso t = origin_[0];
    for (int i = 0; i < 7; ++i) {
      rotate_z(t, q(i));
      t = t * origin_[i + 1];
    }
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
  /// with o_i, z_i the origin and axis of joint i in the base frame ([m/rad], [-]). This is the
  /// velocity of the tip point (libfranka's O_dP_EE form), not the space twist. Also writes
  /// base_T_probe.
  Status jacobian(const Vector7& q, Jacobian& J, Iso& base_T_probe) const {
    J.setZero();
    base_T_probe.setIdentity();
    if (!q.allFinite()) return Status::kNonFiniteInput;
    Eigen::Matrix<Scalar, 3, 7> o, z;
    Iso t = origin_[0];
    for (int i = 0; i < 7; ++i) {
      o.col(i) = t.translation();
      z.col(i) = t.linear().col(2);
      rotate_z(t, q(i));
      t = t * origin_[i + 1];
    }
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

 private:
  /// t = t RotZ(q): the first two columns of R turn, the translation stays.
  static void rotate_z(Iso& t, Scalar q) {
    using std::cos;
    using std::sin;
    const Scalar c = cos(q), s = sin(q);
    const Eigen::Matrix<Scalar, 3, 1> x = t.linear().col(0), y = t.linear().col(1);
    t.linear().col(0) = c * x + s * y;
    t.linear().col(1) = c * y - s * x;
  }

  Iso origin_[8] = {Iso::Identity(), Iso::Identity(), Iso::Identity(), Iso::Identity(),
                    Iso::Identity(), Iso::Identity(), Iso::Identity(), Iso::Identity()};
  Iso flange_T_probe_;
};

}  // namespace asee
