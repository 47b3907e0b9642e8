// SPDX-License-Identifier: MIT
// A test-side arm that executes commands as the robot would, and flags what the robot (or
// libfranka before it) would stop on. Independent of the library's kinematics: the chain is
// built in Orocos KDL from the maker's description (support/kdl_arms.hpp: Franka's published
// modified DH table, the iiwa's URDF), and the Cartesian command is inverted with Eigen's
// complete orthogonal decomposition (undamped, minimum norm), as a Franka turns O_dP_EE into
// joint motion itself.
//
// Each 1 ms step takes one command: a Cartesian velocity of the end effector (= probe tip) in
// the base frame, [v; omega] (linear first) [m/s; rad/s], or joint velocities [rad/s]; the
// joints integrate it (q += qdot T). Checked at every step (finite differences of the
// commanded samples at T = 1 ms, as libfranka differentiates them):
//   joint position   q_min <= q <= q_max after the step                   (RobotModel)
//   joint velocity   lower(q) <= qdot <= upper(q) (FR3: position-dependent) (RobotModel)
//   joint accel.     |(qdot_k - qdot_{k-1}) / T| <= qddot_max
//   joint jerk       |(qddot_k - qddot_{k-1}) / T| <= qdddot_max
//   limitRate        libfranka's own franka::limitRate (safety/franka_oracle.hpp) would change
//                    the command by more than 1e-9: the Cartesian command (Cartesian path) or
//                    the joint velocity command (joint path; FR3 with RobotModel's bounds).
//                    Franka only: the iiwa's FRI has no limiter (has_rate_limiter() false)
//   non-finite       a command or the inverse of a Cartesian command is not finite
// Informational (not a reflex here, reported): the worst ratio of the tip's Cartesian velocity,
// acceleration and jerk norms to RobotModel::cartesian, and on the FR3 a joint velocity
// outside libfranka 0.21.2's own FR3 table (computeUpper/LowerLimitsJointVelocity).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>

#include "asee/robot/robot_model.hpp"
#include "safety/franka_oracle.hpp"
#include "support/kdl_arms.hpp"

namespace asee_test::safety {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Vector7 = Eigen::Matrix<double, 7, 1>;
using Matrix67 = Eigen::Matrix<double, 6, 7>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

using kdl_arms::from_kdl;
using kdl_arms::to_kdl;

/// The library's model of this binary's arm (franka_oracle::arm_name): the limits it checks.
inline asee::RobotModel test_robot() {
  asee::RobotModel m;
  asee::find_robot_model(franka_oracle::arm_name(), m);
  return m;
}

/// This binary's arm as a KDL chain from its maker's description (support/kdl_arms.hpp).
inline KDL::Chain arm_chain(const Eigen::Isometry3d& flange_T_tip) {
  return kdl_arms::chain_of(franka_oracle::arm_name(), flange_T_tip);
}

/// Forward kinematics and the tip Jacobian from the KDL chain. The Jacobian is KDL's:
/// reference point at the tip, expressed in the base frame, rows [v; omega] (linear first),
/// i.e. the map from qdot to libfranka's O_dP_EE with EE = tip.
class KdlArm {
 public:
  explicit KdlArm(const Eigen::Isometry3d& flange_T_tip)
      : chain_(arm_chain(flange_T_tip)), fk_(chain_), jac_(chain_), q_(7), J_(7) {}
  // The KDL solvers hold a reference to chain_: no copies, no moves.
  KdlArm(const KdlArm&) = delete;
  KdlArm& operator=(const KdlArm&) = delete;

  Eigen::Isometry3d forward(const Vector7& q) {
    load(q);
    KDL::Frame F;
    fk_.JntToCart(q_, F);
    return from_kdl(F);
  }

  Matrix67 jacobian(const Vector7& q) {
    load(q);
    jac_.JntToJac(q_, J_);
    return J_.data;  // 6 x 7
  }

  unsigned joints() const { return chain_.getNrOfJoints(); }

 private:
  void load(const Vector7& q) {
    for (int i = 0; i < 7; ++i) q_(i) = q(i);
  }
  KDL::Chain chain_;
  KDL::ChainFkSolverPos_recursive fk_;
  KDL::ChainJntToJacSolver jac_;
  KDL::JntArray q_;
  KDL::Jacobian J_;
};

/// The rotation vector (axis times angle [rad]) of R.
inline Eigen::Vector3d rotation_log(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

/// Smallest singular value of the tip Jacobian [mixed m/rad, as asee's guard measures it].
inline double sigma_min(const Matrix67& J) {
  Eigen::JacobiSVD<Matrix67> svd(J);
  return svd.singularValues()(5);
}

/// Joint 4 angle of this arm's elbow singularity [rad] (kdl_arms::elbow_singular_q4).
inline double elbow_singular_q4() { return kdl_arms::elbow_singular_q4(franka_oracle::arm_name()); }

/// The skin: a plane under the probe with a linear spring along its normal. normal_in points
/// into the body (the direction the probe z should take); force = stiffness * penetration of
/// the tip.
struct SkinPlane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();          ///< a point of the surface, base frame [m]
  Eigen::Vector3d normal_in = Eigen::Vector3d(0, 0, -1);    ///< unit normal into the body, base frame
  double stiffness = 1000.0;                                ///< [N/m] (1 N/mm)

  double penetration(const Eigen::Vector3d& p) const { return std::max(0.0, (p - point).dot(normal_in)); }
  double force(const Eigen::Vector3d& p) const { return stiffness * penetration(p); }
  /// Distance from o along the unit direction d to the surface [m]; NaN if d does not reach it.
  double depth_along(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    const double c = d.dot(normal_in);
    if (!(c > 1e-6)) return std::numeric_limits<double>::quiet_NaN();
    const double t = (point - o).dot(normal_in) / c;
    return t > 0 ? t : std::numeric_limits<double>::quiet_NaN();
  }
};

enum class CommandKind { kCartesian, kJoint };

/// What the robot (or libfranka) would stop on.
enum Reflex : int {
  kJointPosition = 0,
  kJointVelocity,
  kJointAcceleration,
  kJointJerk,
  kLimitRate,
  kNonFinite,
  kReflexKinds
};

inline const char* reflex_name(int r) {
  switch (r) {
    case kJointPosition: return "joint_position";
    case kJointVelocity: return "joint_velocity";
    case kJointAcceleration: return "joint_acceleration";
    case kJointJerk: return "joint_jerk";
    case kLimitRate: return "limit_rate";
    case kNonFinite: return "non_finite";
    default: return "?";
  }
}

/// The first occurrence of one kind.
struct Event {
  long step = -1;      ///< 1 ms step index (-1: never)
  int index = -1;      ///< joint (0-based) or command component
  double value = 0;    ///< offending value
  double limit = 0;    ///< the bound it broke
};

struct ArmReport {
  std::array<long, kReflexKinds> count{};
  std::array<Event, kReflexKinds> first{};
  double worst_vel_ratio = 0, worst_acc_ratio = 0, worst_jerk_ratio = 0;
  int worst_vel_joint = -1, worst_acc_joint = -1, worst_jerk_joint = -1;
  long worst_acc_step = -1, worst_jerk_step = -1;
  /// Worst ratio of the tip's |v|, |a|, |j| (linear and rotational) to RobotModel::cartesian.
  double worst_cart_ratio = 0;
  const char* worst_cart_what = "";
  /// Largest change limitRate made to any command component (0 if it never changed one).
  double worst_limit_rate_change = 0;
  /// FR3: samples with a joint velocity outside libfranka 0.21.2's own table, worst ratio.
  long table_count = 0;
  double worst_table_ratio = 0;
  Event table_first{};
  long steps = 0;

  long reflexes() const {
    long n = 0;
    for (long c : count) n += c;
    return n;
  }
};

/// The arm: state q, the last commanded joint velocity and acceleration, the last Cartesian
/// command and its acceleration; one step() per 1 ms.
class ArmModel {
 public:
  static constexpr double kT = 0.001;               ///< [s] libfranka's period
  static constexpr double kLimitRateTol = 1e-9;     ///< fixed point of limitRate [m/s, rad/s]

  ArmModel(const asee::RobotModel& m, CommandKind kind, const Eigen::Isometry3d& flange_T_tip, const Vector7& q0)
      : model_(m), kind_(kind), kdl_(flange_T_tip), q_(q0) {}

  /// One period of the Cartesian interface: V = O_dP_EE_c, tip velocity in base [v; omega].
  void step_cartesian(const Vector6& V) {
    ++rep_.steps;
    Vector7 qdot = Vector7::Zero();
    const Matrix67 J = kdl_.jacobian(q_);
    if (!V.allFinite()) {
      flag(kNonFinite, 0, 0.0, 0.0);
    } else {
      check_cartesian_limit_rate(V);
      cartesian_ratios(V);
      cod_.compute(J);
      qdot = cod_.solve(V);  // undamped minimum-norm inverse, as the robot's
      if (!qdot.allFinite()) {
        flag(kNonFinite, 0, 0.0, 0.0);
        qdot.setZero();
      }
    }
    if (V.allFinite()) {
      last_V_acc_ = (V - last_V_) / kT;
      last_V_ = V;
    }
    joint_step(qdot);
  }

  /// One period of the joint velocity interface: qdot = dq_c [rad/s].
  void step_joint(const Vector7& qdot_c) {
    ++rep_.steps;
    Vector7 qdot = qdot_c;
    if (!qdot.allFinite()) {
      flag(kNonFinite, 0, 0.0, 0.0);
      qdot.setZero();
    } else {
      check_joint_limit_rate(qdot);
      const Matrix67 J = kdl_.jacobian(q_);
      const Vector6 V = J * qdot;  // the tip's twist: informational on this interface
      cartesian_ratios(V);
      last_V_acc_ = (V - last_V_) / kT;
      last_V_ = V;
    }
    joint_step(qdot);
  }

  void step(const Vector6& V, const Vector7& qdot) {
    if (kind_ == CommandKind::kCartesian)
      step_cartesian(V);
    else
      step_joint(qdot);
  }

  const Vector7& q() const { return q_; }
  const Vector7& qdot() const { return last_qdot_; }
  Eigen::Isometry3d base_T_tip() { return kdl_.forward(q_); }
  KdlArm& kdl() { return kdl_; }
  const ArmReport& report() const { return rep_; }
  const asee::RobotModel& model() const { return model_; }

 private:
  void flag(int kind, int index, double value, double limit) {
    if (rep_.count[kind]++ == 0) rep_.first[kind] = Event{rep_.steps - 1, index, value, limit};
  }

  static franka_oracle::Array6 arr6(const Vector6& v) {
    franka_oracle::Array6 a;
    for (int i = 0; i < 6; ++i) a[i] = v(i);
    return a;
  }
  static franka_oracle::Array7 arr7(const Vector7& v) {
    franka_oracle::Array7 a;
    for (int i = 0; i < 7; ++i) a[i] = v(i);
    return a;
  }

  void check_cartesian_limit_rate(const Vector6& V) {
    if (!franka_oracle::has_rate_limiter()) return;
    const franka_oracle::Array6 out = franka_oracle::limit_rate_cartesian(arr6(V), arr6(last_V_), arr6(last_V_acc_));
    double worst = 0;
    int at = 0;
    for (int i = 0; i < 6; ++i) {
      const double d = std::fabs(out[i] - V(i));
      if (!(d <= worst)) {
        worst = d;
        at = i;
      }
    }
    rep_.worst_limit_rate_change = std::max(rep_.worst_limit_rate_change, worst);
    if (!(worst <= kLimitRateTol)) flag(kLimitRate, at, V(at), out[at]);
  }

  void check_joint_limit_rate(const Vector7& qdot) {
    if (!franka_oracle::has_rate_limiter()) return;
    franka_oracle::Array7 up, lo;
    for (int i = 0; i < 7; ++i) {
      up[i] = model_.qdot_upper(i, q_(i));
      lo[i] = model_.qdot_lower(i, q_(i));
    }
    const franka_oracle::Array7 out =
        franka_oracle::limit_rate_joint_velocity(up, lo, arr7(qdot), arr7(last_qdot_), arr7(last_qddot_));
    double worst = 0;
    int at = 0;
    for (int i = 0; i < 7; ++i) {
      const double d = std::fabs(out[i] - qdot(i));
      if (!(d <= worst)) {
        worst = d;
        at = i;
      }
    }
    rep_.worst_limit_rate_change = std::max(rep_.worst_limit_rate_change, worst);
    if (!(worst <= kLimitRateTol)) flag(kLimitRate, at, qdot(at), out[at]);
  }

  void cartesian_ratios(const Vector6& V) {
    const asee::CartesianLimits& c = model_.cartesian;
    const Vector6 A = (V - last_V_) / kT;
    const Vector6 Jk = (A - last_V_acc_) / kT;
    const double r[6] = {V.head<3>().norm() / c.max_lin_vel,  A.head<3>().norm() / c.max_lin_acc,
                         Jk.head<3>().norm() / c.max_lin_jerk, V.tail<3>().norm() / c.max_rot_vel,
                         A.tail<3>().norm() / c.max_rot_acc,  Jk.tail<3>().norm() / c.max_rot_jerk};
    static const char* const what[6] = {"lin_vel", "lin_acc", "lin_jerk", "rot_vel", "rot_acc", "rot_jerk"};
    for (int i = 0; i < 6; ++i)
      if (r[i] > rep_.worst_cart_ratio) {
        rep_.worst_cart_ratio = r[i];
        rep_.worst_cart_what = what[i];
      }
  }

  /// |x| / bound with bound >= 0; infinite for x != 0 against a zero bound.
  static double ratio(double x, double bound) {
    const double ax = std::fabs(x);
    if (ax == 0) return 0;
    return bound > 0 ? ax / bound : std::numeric_limits<double>::infinity();
  }

  void joint_step(const Vector7& qdot) {
    const long k = rep_.steps - 1;
    const bool table = franka_oracle::has_velocity_table();
    franka_oracle::Array7 tup{}, tlo{};
    if (table) {
      tup = franka_oracle::upper_velocity_table(arr7(q_));
      tlo = franka_oracle::lower_velocity_table(arr7(q_));
    }
    for (int i = 0; i < 7; ++i) {
      const double v = qdot(i);
      const double up = model_.qdot_upper(i, q_(i)), lo = model_.qdot_lower(i, q_(i));
      const double rv = v >= 0 ? ratio(v, up) : ratio(v, -lo);
      if (rv > rep_.worst_vel_ratio) {
        rep_.worst_vel_ratio = rv;
        rep_.worst_vel_joint = i;
      }
      if (v > up || v < lo) flag(kJointVelocity, i, v, v > up ? up : lo);
      if (table) {
        const double rt = v >= 0 ? ratio(v, tup[i]) : ratio(v, -tlo[i]);
        // A negative table bound (libfranka subtracts its tolerance) at rest is no violation.
        const bool out = v > std::max(tup[i], 0.0) || v < std::min(tlo[i], 0.0);
        if (out) {
          if (rep_.table_count++ == 0) rep_.table_first = Event{k, i, v, v > 0 ? tup[i] : tlo[i]};
          rep_.worst_table_ratio = std::max(rep_.worst_table_ratio, rt);
        }
      }
      const double a = (v - last_qdot_(i)) / kT;
      const double ra = std::fabs(a) / model_.qddot_max[i];
      if (ra > rep_.worst_acc_ratio) {
        rep_.worst_acc_ratio = ra;
        rep_.worst_acc_joint = i;
        rep_.worst_acc_step = k;
      }
      if (ra > 1) flag(kJointAcceleration, i, a, model_.qddot_max[i]);
      const double j = (a - last_qddot_(i)) / kT;
      const double rj = std::fabs(j) / model_.qdddot_max[i];
      if (rj > rep_.worst_jerk_ratio) {
        rep_.worst_jerk_ratio = rj;
        rep_.worst_jerk_joint = i;
        rep_.worst_jerk_step = k;
      }
      if (rj > 1) flag(kJointJerk, i, j, model_.qdddot_max[i]);
      last_qddot_(i) = a;
      last_qdot_(i) = v;
    }
    q_ += qdot * kT;
    for (int i = 0; i < 7; ++i) {
      if (q_(i) > model_.q_max[i]) flag(kJointPosition, i, q_(i), model_.q_max[i]);
      if (q_(i) < model_.q_min[i]) flag(kJointPosition, i, q_(i), model_.q_min[i]);
    }
  }

  asee::RobotModel model_;
  CommandKind kind_;
  KdlArm kdl_;
  Eigen::CompleteOrthogonalDecomposition<Matrix67> cod_{6, 7};
  Vector7 q_;
  Vector7 last_qdot_ = Vector7::Zero();
  Vector7 last_qddot_ = Vector7::Zero();
  Vector6 last_V_ = Vector6::Zero();
  Vector6 last_V_acc_ = Vector6::Zero();
  ArmReport rep_{};
};

}  // namespace asee_test::safety
