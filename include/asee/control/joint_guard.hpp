// SPDX-License-Identifier: MIT
// The joint-space consequence of a tip twist, bounded before the command leaves the library.
// A Franka executing a Cartesian velocity command turns it into joint motion itself, with an
// undamped inverse: eq. (5), q_dot = J^+ V, taken here without damping, as the robot does.
// The whole twist is scaled (its direction kept) so that every joint stays inside its
// (position-dependent) velocity bounds, brakes before its soft position limit, and slows in
// proportion near a singularity; a part of it named by the caller (the force law's motion
// along the probe axis) then gets back what the bounds leave. Fixed-size Eigen only: no heap
// allocation. With asee::instances (core/instances.hpp) guard_tip_twist<double> is compiled
// once, in the library.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "asee/core/instances.hpp"
#include "asee/core/status.hpp"
#include "asee/robot/robot_model.hpp"

namespace asee {

/// Settings of the joint guard. Library choices, each with its reason.
struct JointGuardSettings {
  /// Share of the robot's joint velocity bound a command may use [-]: room for the 1 kHz
  /// shaper's lag and for the change of J^+ within a control frame.
  double velocity_fraction = 0.5;
  /// Soft limit inside each joint position limit [rad]: no command moves a joint past
  /// q_max - limit_margin or below q_min + limit_margin. 0.05 rad lies outside the FR3's
  /// zero-velocity bands (at most 0.0113 rad wide, joint 4, in libfranka 0.21.2), so the
  /// robot's own bound is never the one that stops the joint.
  double limit_margin = 0.05;
  /// Braking toward the soft limit [rad/s^2]: |q_dot| <= sqrt(2 brake_acc d), d the distance
  /// left to the soft limit. Below the 1 kHz shaper's joint acceleration, so it can follow.
  double brake_acc = 0.3;
  /// Smallest singular value of the tip Jacobian [m/rad] below which the twist slows
  /// (singular_slowdown: the joint speeds fall to zero at singular_stop) and kNearSingular is
  /// reported.
  double singular_threshold = 0.03;
  /// sigma_min [m/rad] at or below which the command stops (the inverse is not trusted).
  double singular_stop = 0.002;
  /// Joint-centering gain in the Jacobian's null space [rad/s per unit of normalised
  /// distance from mid-range] (joint-velocity path only; the robot's own inverse has none).
  double nullspace_gain = 0.3;
  /// Bound on each joint's null-space velocity [rad/s].
  double nullspace_max = 0.1;
};

/// What the guard did with one command.
struct JointGuardReport {
  double scale = 1.0;          ///< factor applied to the whole twist [-], in [0, 1]
  double scale_keep = 1.0;     ///< factor applied to V_keep [-], in [scale, 1]
  double sigma_min = 0.0;      ///< smallest singular value of the tip Jacobian [m/rad]
  bool near_singular = false;  ///< sigma_min < singular_threshold: slowed (or stopped)
  bool sigma_away = false;     ///< near a singularity, the task raises sigma_min: not slowed
  bool joint_limit = false;    ///< a joint at its soft limit was asked to go further: stopped there
  bool velocity_bound = false; ///< a joint velocity bound scaled the twist
  /// The bound that scaled the twist is a joint's braking curve toward its soft limit: the arm
  /// slows as the joint nears it (joint_limit comes only once it is there).
  bool joint_braking = false;
};

/// Which joints' bounds are their braking curve toward a soft limit rather than their speed.
struct BrakingBounds {
  std::array<bool, 7> hi{}, lo{};
};

/// Joint velocity bounds at q [rad/s], lo <= 0 <= hi: velocity_fraction of the robot's
/// (position-dependent) bounds, and the braking curve toward each soft limit; `braking`, when
/// given, says which of the two each bound is.
template <class Scalar>
void joint_velocity_bounds(const RobotModel& m, const JointGuardSettings& s, const Eigen::Matrix<Scalar, 7, 1>& q,
                           Eigen::Matrix<Scalar, 7, 1>& lo, Eigen::Matrix<Scalar, 7, 1>& hi,
                           BrakingBounds* braking = nullptr) {
  using std::sqrt;
  for (int i = 0; i < 7; ++i) {
    const double qi = double(q(i));
    const double up_room = m.q_max[i] - s.limit_margin - qi;
    const double down_room = qi - (m.q_min[i] + s.limit_margin);
    const double brake_up = up_room > 0 ? sqrt(2.0 * s.brake_acc * up_room) : 0.0;
    const double brake_down = down_room > 0 ? sqrt(2.0 * s.brake_acc * down_room) : 0.0;
    const double speed_up = s.velocity_fraction * m.qdot_upper(i, qi);
    const double speed_down = -s.velocity_fraction * m.qdot_lower(i, qi);
    hi(i) = Scalar(std::fmin(speed_up, brake_up));
    lo(i) = Scalar(-std::fmin(speed_down, brake_down));
    if (braking) {
      braking->hi[static_cast<std::size_t>(i)] = brake_up < speed_up;
      braking->lo[static_cast<std::size_t>(i)] = brake_down < speed_down;
    }
  }
}

/// Factor on the twist near a singularity, in [0, 1]: 1 at sigma_min >= singular_threshold,
/// 0 at sigma_min <= singular_stop, and between them
///   (sigma_min / singular_threshold) (sigma_min - singular_stop) / (singular_threshold - singular_stop).
/// J^+ grows as 1 / sigma_min, so the first factor alone left the joints at |V| /
/// singular_threshold all the way in, and the stop at singular_stop then came from full speed
/// (the shaper braking through the singularity); the second takes the joint speeds to zero at
/// singular_stop, so the arm creeps up to it instead.
inline double singular_slowdown(const JointGuardSettings& s, double sigma_min) {
  if (!(sigma_min < s.singular_threshold)) return 1.0;
  if (!(sigma_min > s.singular_stop)) return 0.0;
  return sigma_min / s.singular_threshold * (sigma_min - s.singular_stop) / (s.singular_threshold - s.singular_stop);
}

/// The slowdown the guard applies: singular_slowdown while sigma_min falls (or holds), 1 while
/// it rises. Leaving a singular neighbourhood the joint speeds fall as 1 / sigma_min by
/// themselves, and the velocity bounds still hold them; slowing there too left the arm creeping
/// where it started (tests/safety sweep: starts within 5 deg of a singularity never reached
/// the skin). The caller judges the trend from sigma_min of its previous call.
inline double singular_factor(const JointGuardSettings& s, double sigma_min, bool sigma_rising) {
  return sigma_rising ? 1.0 : singular_slowdown(s, sigma_min);
}

/// Whether sigma_min rose from one call of the guard to the next: push each call's sigma_min,
/// pass rising() to the next (false until two values are in).
class SigmaTrend {
 public:
  void push(double sigma_min) {
    rising_ = prev_ >= 0.0 && sigma_min > prev_;
    prev_ = sigma_min;
  }
  bool rising() const { return rising_; }

 private:
  double prev_ = -1.0;  // [m/rad] (-1: none yet)
  bool rising_ = false;
};

/// Largest s in [0, 1] with lo <= s x + n <= hi (n already inside the bounds).
template <class Scalar>
Scalar scale_into_bounds(const Eigen::Matrix<Scalar, 7, 1>& x, const Eigen::Matrix<Scalar, 7, 1>& n,
                         const Eigen::Matrix<Scalar, 7, 1>& lo, const Eigen::Matrix<Scalar, 7, 1>& hi) {
  Scalar s = 1;
  for (int i = 0; i < 7; ++i) {
    if (x(i) > Scalar(0) && s * x(i) + n(i) > hi(i)) s = (hi(i) - n(i)) / x(i);
    if (x(i) < Scalar(0) && s * x(i) + n(i) < lo(i)) s = (lo(i) - n(i)) / x(i);
  }
  return s > Scalar(0) ? s : Scalar(0);
}

namespace detail {

/// Largest s in [0, 1] with lo <= s a + b <= hi, and the joint whose bound sets it (critical,
/// -1 when s = 1 fits); 0 (critical -1) when b itself is outside the bounds.
template <class Scalar>
Scalar task_scale(const Eigen::Matrix<Scalar, 7, 1>& a, const Eigen::Matrix<Scalar, 7, 1>& b,
                  const Eigen::Matrix<Scalar, 7, 1>& lo, const Eigen::Matrix<Scalar, 7, 1>& hi, int& critical) {
  critical = -1;
  for (int i = 0; i < 7; ++i)
    if (b(i) > hi(i) || b(i) < lo(i)) return 0;
  Scalar s = 1;
  for (int i = 0; i < 7; ++i) {
    if (a(i) > Scalar(0) && s * a(i) + b(i) > hi(i)) {
      s = (hi(i) - b(i)) / a(i);
      critical = i;
    }
    if (a(i) < Scalar(0) && s * a(i) + b(i) < lo(i)) {
      s = (lo(i) - b(i)) / a(i);
      critical = i;
    }
  }
  return s > Scalar(0) ? s : Scalar(0);
}

/// The joint path's way out of a singular neighbourhood: below singular_threshold the joint
/// velocity, of norm up to nullspace_max [rad/s] (all of it at singular_stop, none at the
/// threshold), points along the gradient of sigma_min projected into the null space of J, so
/// the tip stays still (moving along the smallest singular direction as well moved the tip into
/// the skin while the slowed task could not retract as fast: tests/safety sweep, elbow starts,
/// 10.7 N against the 10 N cap). The gradient is exact (sigma_gradient). Without it a start at a
/// singularity (sigma_min <= singular_stop) never moved, and one near it crept (tests/safety
/// sweep, joint path: most of the unsettled runs whose aligned pose is reachable). Zero when
/// sigma_min >= singular_threshold; scaled into [lo, hi].
/// The gradient of sigma_min over q [m/rad per rad], exact: d sigma_min / d q_k = u^T (dJ/dq_k) v,
/// u and v the smallest singular pair of J (u from the eigen-decomposition `es` of J J^T), with
/// dJ/dq_k from J itself (a revolute chain, reference point at the tip: column i < k gets
/// [z_i x Jv_k; 0], column i >= k gets [z_k x Jv_i; z_k x z_i]). Zero where v is undefined.
template <class Scalar>
Eigen::Matrix<Scalar, 7, 1> sigma_gradient(const Eigen::Matrix<Scalar, 6, 7>& J,
                                           const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, 6, 6>>& es) {
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  const Eigen::Matrix<Scalar, 6, 1> u = es.eigenvectors().col(0);
  Vector7 v = J.transpose() * u;
  const Scalar vn = v.norm();
  if (!(vn > Scalar(1e-12))) return Vector7::Zero();
  v /= vn;
  const Vector3 uv = u.template head<3>(), uw = u.template tail<3>();
  Vector7 g;
  for (int k = 0; k < 7; ++k) {
    const Vector3 zk = J.template block<3, 1>(3, k), Jvk = J.template block<3, 1>(0, k);
    Scalar gk = 0;
    for (int i = 0; i < 7; ++i) {
      const Vector3 zi = J.template block<3, 1>(3, i), Jvi = J.template block<3, 1>(0, i);
      gk += i < k ? v(i) * uv.dot(zi.cross(Jvk)) : v(i) * (uv.dot(zk.cross(Jvi)) + uw.dot(zk.cross(zi)));
    }
    g(k) = gk;
  }
  return g;
}

template <class Scalar>
Eigen::Matrix<Scalar, 7, 1> singular_escape(const Eigen::Matrix<Scalar, 6, 7>& J,
                                            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, 6, 6>>& es,
                                            const JointGuardSettings& s, const Eigen::Matrix<Scalar, 7, 1>& lo,
                                            const Eigen::Matrix<Scalar, 7, 1>& hi,
                                            const Eigen::Matrix<Scalar, 7, 1>& gradient) {
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  using std::sqrt;
  const Scalar l0 = es.eigenvalues()(0);
  const Scalar sigma = l0 > Scalar(0) ? sqrt(l0) : Scalar(0);
  if (!(sigma < Scalar(s.singular_threshold)) || !(s.nullspace_max > 0.0)) return Vector7::Zero();
  Vector7 g = gradient;
  // Within the null space: remove all six right singular vectors (v_min too: moving along it
  // moves the tip, into the skin where the slowed task cannot retract as fast).
  for (int j = 0; j < 6; ++j) {
    const Scalar lj = es.eigenvalues()(j);
    if (!(lj > Scalar(0))) continue;
    const Vector7 vj = J.transpose() * es.eigenvectors().col(j) / sqrt(lj);
    g -= vj.dot(g) * vj;
  }
  const Scalar gn = g.norm();
  if (!(gn > Scalar(1e-12)) || !g.allFinite()) return Vector7::Zero();
  const double reach = (s.singular_threshold - double(sigma)) / (s.singular_threshold - s.singular_stop);
  Vector7 e = Scalar(s.nullspace_max * std::fmin(1.0, reach)) / gn * g;
  e *= scale_into_bounds<Scalar>(e, Vector7::Zero(), lo, hi);
  return e;
}

/// Saturation in the null space (Flacco, De Luca and Khatib, "Control of redundant robots
/// under hard joint constraints: saturation in the null space", IEEE T-RO 2015): the joint
/// whose bound cuts the task is held at that bound and the other six take the task over,
/// q_dot = q_N + (J W)^+ (s V - J q_N), with W dropping the held joint and q_N holding it.
/// Kept only when it carries more of the task (s) than scale already does, and when J W is at
/// least sigma_floor from singular: a 6-D task on 7 joints leaves room for one held joint.
/// Without it the joint path stopped wherever the robot's own inverse pushed one joint onto its
/// soft limit (tests/safety sweep, joint path: most unsettled runs, joint 2 at its limit with
/// the probe 10 mm above the skin).
template <class Scalar>
void saturate_in_null_space(const Eigen::Matrix<Scalar, 6, 7>& J, const Eigen::Matrix<Scalar, 6, 1>& V,
                            const Eigen::Matrix<Scalar, 7, 1>& lo, const Eigen::Matrix<Scalar, 7, 1>& hi,
                            Scalar sigma_floor, int critical, Eigen::Matrix<Scalar, 7, 6>& P,
                            Eigen::Matrix<Scalar, 7, 1>& a, Eigen::Matrix<Scalar, 7, 1>& b, Scalar& scale) {
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  Eigen::Matrix<Scalar, 6, 7> JW = J;
  JW.col(critical).setZero();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, 6, 6>> es(JW.lazyProduct(JW.transpose()));
  if (es.info() != Eigen::Success || !(es.eigenvalues()(0) > sigma_floor * sigma_floor)) return;
  const Eigen::Matrix<Scalar, 6, 1> w = es.eigenvalues().cwiseInverse();
  const Eigen::Matrix<Scalar, 7, 6> PW = JW.transpose() * (es.eigenvectors() * w.asDiagonal() * es.eigenvectors().transpose());
  Vector7 qN = Vector7::Zero();
  qN(critical) = a(critical) > Scalar(0) ? hi(critical) : lo(critical);
  const Vector7 aw = PW * V;
  const Vector7 bw = qN - PW * (J * qN);
  int next = -1;
  const Scalar sw = task_scale(aw, bw, lo, hi, next);
  if (!(sw > scale) || !(aw.allFinite() && bw.allFinite())) return;
  P = PW;
  a = aw;
  b = bw;
  scale = sw;
}

}  // namespace detail

/// Bounds the joint-space consequence of the tip twist V_tip = [p_dot; omega] (base frame,
/// linear first, [m/s; rad/s]) at joint positions q, with J_tip the geometric Jacobian of the
/// tip (linear first). Writes the scaled twist V_out = scale V_tip and the joint velocities
/// qdot = scale J^+ V_tip, and with `nullspace` (the joint path) the bounded null-space terms:
/// joint centering, the way out of a singularity (detail::singular_escape), and, when one
/// joint's bound cuts the task, that joint held at its bound while the other six carry it
/// (detail::saturate_in_null_space); J qdot = V_out either way.
/// `sigma_rising`: sigma_min has risen since the caller's previous call (singular_factor).
/// `q_center` (null: mid-range), where the joint path's null-space term centers the joints
/// (the session's return: the start's joints).
/// `V_keep`, a part of V_tip (zero: none): once the whole twist is scaled, this part gets back
/// as much of its speed as every joint bound allows, at most the singular slowdown, and none
/// while a joint at its soft limit is pushed further (joint_limit): V_out = scale V_tip +
/// (scale_keep - scale) V_keep. The controller names the force law's motion along the probe
/// axis: scaled with a turn that needs fast joints (tests/safety sweep, Panda run 81: to 6%),
/// the landing waited for the turn, and the turn about a still tip ran joint 1 into its soft
/// limit, which the ideal arm's turn while pressing stays clear of.
/// The null-space term is faded like the task near a singularity (singular_factor): it is made
/// of the same inverse, and centering q2 on 0 with q3 near pi / 2 drove the FR3 into the
/// shoulder singularity (sweep run 118, joint path: sigma_min 0.037 -> 0.0046 m/rad) and onto
/// another branch, where joint 6 crawled along its braking curve short of the normal.
/// Returns kOk, kNearSingular (slowed or stopped), kJointLimit (a joint at its soft limit
/// would go further and no other joint can take its share: the task is cut there), or
/// kNonFiniteInput (all zero).
template <class Scalar>
Status guard_tip_twist(const RobotModel& m, const JointGuardSettings& s, const Eigen::Matrix<Scalar, 6, 7>& J_tip,
                       const Eigen::Matrix<Scalar, 7, 1>& q, const Eigen::Matrix<Scalar, 6, 1>& V_tip, bool nullspace,
                       Eigen::Matrix<Scalar, 7, 1>& qdot, Eigen::Matrix<Scalar, 6, 1>& V_out, JointGuardReport& rep,
                       bool sigma_rising = false,
                       const Eigen::Matrix<Scalar, 6, 1>& V_keep = Eigen::Matrix<Scalar, 6, 1>::Zero(),
                       const Eigen::Matrix<Scalar, 7, 1>* q_center = nullptr) {
  using Vector7 = Eigen::Matrix<Scalar, 7, 1>;
  using std::sqrt;
  qdot.setZero();
  V_out.setZero();
  rep = JointGuardReport{};
  rep.scale = 0;
  rep.scale_keep = 0;
  if (!(J_tip.allFinite() && q.allFinite() && V_tip.allFinite() && V_keep.allFinite())) return Status::kNonFiniteInput;
  // Undamped minimum-norm inverse J^+ = J^T (J J^T)^-1 from the eigen-decomposition of J J^T.
  const Eigen::Matrix<Scalar, 6, 6> A = J_tip.lazyProduct(J_tip.transpose());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<Scalar, 6, 6>> es(A);
  if (es.info() != Eigen::Success) return Status::kNonFiniteInput;
  const Scalar lmin = es.eigenvalues()(0);
  rep.sigma_min = lmin > Scalar(0) ? double(sqrt(lmin)) : 0.0;
  Vector7 lo, hi;
  BrakingBounds braking;
  joint_velocity_bounds(m, s, q, lo, hi, &braking);
  // The gradient of sigma_min near a singularity, once: the way out below and sigma_away.
  const bool near = rep.sigma_min < s.singular_threshold;
  const Vector7 gradient = near ? detail::sigma_gradient(J_tip, es) : Vector7::Zero();
  // On the joint path, near a singularity, the joints also climb out of it (singular_escape).
  const Vector7 escape = nullspace ? detail::singular_escape(J_tip, es, s, lo, hi, gradient) : Vector7::Zero();
  if (rep.sigma_min <= s.singular_stop) {
    rep.near_singular = true;
    qdot = escape;
    return Status::kNearSingular;
  }
  const Eigen::Matrix<Scalar, 6, 1> w = es.eigenvalues().cwiseInverse();
  const Eigen::Matrix<Scalar, 6, 6> Ainv = es.eigenvectors() * w.asDiagonal() * es.eigenvectors().transpose();
  const Eigen::Matrix<Scalar, 7, 6> Jp = J_tip.transpose() * Ainv;
  const Vector7 task = Jp * V_tip;
  // Near a singularity: the task's factor, which the null-space term shares (see above). A task
  // that raises sigma_min (its rate along sigma_gradient) is not slowed: the trend of the
  // caller's previous calls alone missed it where the slowed motion ran along the singular
  // neighbourhood, and a retraction there crept at 2 % of its speed until the stall fault
  // (tests/safety session sweep, stretched-arm starts: 3-5 of ~40 runs per arm and path).
  if (near) rep.sigma_away = gradient.dot(task) > Scalar(0);
  const double r_singular = near ? singular_factor(s, rep.sigma_min, sigma_rising || rep.sigma_away) : 1.0;
  Vector7 n = Vector7::Zero();
  if (nullspace && r_singular > 0.0) {
    Vector7 z;
    for (int i = 0; i < 7; ++i) {
      const Scalar mid = q_center ? (*q_center)(i) : Scalar(0.5 * (m.q_min[i] + m.q_max[i]));
      const Scalar half = Scalar(0.5 * (m.q_max[i] - m.q_min[i]));
      Scalar zi = Scalar(s.nullspace_gain) * (mid - q(i)) / half;
      const Scalar zmax = Scalar(s.nullspace_max);
      z(i) = zi > zmax ? zmax : (zi < -zmax ? -zmax : zi);
    }
    n = Scalar(r_singular) * (z - Jp * (J_tip * z));  // (I - J^+ J) z: no tip motion
  }
  if (nullspace) {
    n += escape;
    n *= scale_into_bounds<Scalar>(n, Vector7::Zero(), lo, hi);
  }
  // qdot(scale) = scale a + b, with P the inverse in use (a = P V_tip): J^+ and the centering
  // term, or on the joint path the saturated joint's solution when that goes further.
  Eigen::Matrix<Scalar, 7, 6> P = Jp;
  Vector7 a = task, b = n;
  int critical = -1;
  Scalar scale = detail::task_scale(a, b, lo, hi, critical);
  // The task first: where the null-space term (centering, the way out of a singularity) takes
  // a bound the task needs, it gets only what the task leaves. Its projection can push a joint
  // toward the soft limit it is braking at (centering q1 of the Panda at its lower limit gave it
  // -0.0019 rad/s, all of that joint's room), and the retraction there stood still (session
  // sweep, Panda joint run 62).
  if (nullspace && scale < Scalar(1) && b.cwiseAbs().maxCoeff() > Scalar(0)) {
    int crit_task = -1;
    const Scalar s_task = detail::task_scale(a, Vector7::Zero().eval(), lo, hi, crit_task);
    if (s_task > scale) {
      scale = s_task;
      critical = crit_task;
      b *= scale_into_bounds<Scalar>(b, scale * a, lo, hi);
    }
  }
  if (nullspace && critical >= 0 && rep.sigma_min >= s.singular_threshold)
    detail::saturate_in_null_space(J_tip, V_tip, lo, hi, Scalar(s.singular_threshold), critical, P, a, b, scale);
  rep.velocity_bound = scale < Scalar(1);
  for (int i = 0; i < 7 && rep.velocity_bound; ++i) {  // which bound: the braking curve, or speed?
    const auto j = static_cast<std::size_t>(i);
    const double v = double(scale * a(i) + b(i)), tol = 1e-9 * std::fmax(1.0, std::fabs(v));
    const bool on_hi = braking.hi[j] && a(i) > Scalar(0) && v >= double(hi(i)) - tol;
    const bool on_lo = braking.lo[j] && a(i) < Scalar(0) && v <= double(lo(i)) + tol;
    if (on_hi || on_lo) rep.joint_braking = true;
  }
  // A joint inside its soft band that the task pushes further out: its bound is 0 there, so
  // the scale stops the task (the null-space term may still move the joint back in). On the
  // joint path a held joint carries no task (its row of P is zero), and a joint the null-space
  // term pulls back in faster than the task pushes it out cuts nothing: only a cut counts.
  for (int i = 0; i < 7; ++i) {
    const bool at_top = double(q(i)) >= m.q_max[i] - s.limit_margin && a(i) > Scalar(0);
    const bool at_bottom = double(q(i)) <= m.q_min[i] + s.limit_margin && a(i) < Scalar(0);
    if ((at_top || at_bottom) && scale < Scalar(1)) rep.joint_limit = true;
  }
  if (rep.sigma_min < s.singular_threshold) {
    rep.near_singular = true;
    const Scalar r = Scalar(r_singular);
    if (r < scale) scale = r;
  }
  rep.scale = double(scale);
  // V_keep's share: as much more than `scale` as the bounds leave with the rest at `scale`.
  Scalar keep = scale;
  const Vector7 task_keep = P * V_keep;
  if (!rep.joint_limit && task_keep.cwiseAbs().maxCoeff() > Scalar(0)) {
    const Scalar room = scale_into_bounds<Scalar>(task_keep, scale * (a - task_keep) + b, lo, hi);
    keep = std::max(scale, std::min(room, Scalar(r_singular)));
  }
  rep.scale_keep = double(keep);
  qdot = scale * a + (keep - scale) * task_keep + b;
  V_out = scale * V_tip + (keep - scale) * V_keep;
  if (!(qdot.allFinite() && V_out.allFinite())) {
    qdot.setZero();
    V_out.setZero();
    rep.scale = 0;
    rep.scale_keep = 0;
    return Status::kNonFiniteInput;
  }
  if (rep.joint_limit) return Status::kJointLimit;
  if (rep.near_singular) return Status::kNearSingular;
  return Status::kOk;
}

#if ASEE_EXTERN_INSTANCES
extern template Status guard_tip_twist<double>(const RobotModel&, const JointGuardSettings&,
                                               const Eigen::Matrix<double, 6, 7>&, const Eigen::Matrix<double, 7, 1>&,
                                               const Eigen::Matrix<double, 6, 1>&, bool, Eigen::Matrix<double, 7, 1>&,
                                               Eigen::Matrix<double, 6, 1>&, JointGuardReport&, bool,
                                               const Eigen::Matrix<double, 6, 1>&, const Eigen::Matrix<double, 7, 1>*);
#endif

}  // namespace asee
