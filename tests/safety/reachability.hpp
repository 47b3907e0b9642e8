// SPDX-License-Identifier: MIT
// Whether a sweep run's task can be done at all within the arm's limits, judged without the
// library: an ideal arm moves the probe along the task's path and the joints follow by the
// undamped minimum-norm inverse of KDL's Jacobian (as the robot inverts a Cartesian command),
// refined by Newton steps on the pose error. The path: landing (the axis turned onto the skin
// normal about the tip while the tip goes down to the holding depth, F_ref / k), then the
// joystick's slide in the skin plane and its twist about the normal, each as long as the
// scenario holds them. Reachable when every joint keeps under the robot's speed limit on the
// scenario's schedule (the landing in the time before the slide), every joint stays inside its soft limits (the guard's
// margin) and the tip Jacobian's sigma_min at or above the guard's singular threshold all
// along (below it the robot's own inverse needs more than 1 / threshold rad/s per m/s, which is
// where the library slows by design); a start already inside either may stay, not go deeper.
// This is the robot's own path for a Cartesian command; on the joint path the library's
// null-space term may find others, so there it is a floor, not the whole of what is reachable.
#pragma once

#include <Eigen/Geometry>
#include <Eigen/QR>

#include <cmath>
#include <cstdint>
#include <vector>

#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include "asee/control/teleop.hpp"
#include "asee/robot/robot_model.hpp"
#include "safety/arm_model.hpp"

namespace asee_test::safety {

struct Reach {
  bool reachable = true;
  double sigma_min = 1e9;  ///< smallest along the path [m/rad]
  int joint = -1;          ///< the joint that left its soft range (-1: none)
  const char* why = "";
};

namespace detail {

inline Vector6 pose_error(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to) {
  Vector6 e;
  e.head<3>() = to.translation() - from.translation();
  e.tail<3>() = rotation_log(to.linear() * from.linear().transpose());
  return e;
}

}  // namespace detail

/// The ideal arm from q0 along the poses of `path` (each reached through `steps` interpolated
/// poses, in durations[i] [s]: no joint faster than the robot's q_dot_max), with `margin` [rad] inside the joint limits and sigma_min >= `sigma_threshold`; a
/// joint that starts inside its margin may not go further out, and a start with sigma_min below
/// the threshold may not go below its own.
inline Reach reach_path(KdlArm& arm, const asee::RobotModel& m, Vector7 q, const std::vector<Eigen::Isometry3d>& path,
                        const std::vector<double>& durations, double margin, double sigma_threshold, int steps = 150) {
  Reach r;
  // A start already inside a soft band or a singular neighbourhood may stay there, no deeper.
  Vector7 lo, hi;
  for (int j = 0; j < 7; ++j) {
    lo(j) = std::min(q(j), m.q_min[j] + margin);
    hi(j) = std::max(q(j), m.q_max[j] - margin);
  }
  const double sigma_floor = std::min(sigma_threshold, sigma_min(arm.jacobian(q)));
  Eigen::CompleteOrthogonalDecomposition<Matrix67> cod;
  Eigen::Isometry3d from = arm.forward(q);
  for (std::size_t seg = 0; seg < path.size(); ++seg) {
    const Eigen::Isometry3d& to = path[seg];
    const Eigen::Quaterniond qa(from.linear()), qb(to.linear());
    const double dt = durations[seg] / steps;
    for (int k = 1; k <= steps; ++k) {
      const Vector7 q_before = q;
      const double a = double(k) / steps;
      Eigen::Isometry3d goal = Eigen::Isometry3d::Identity();
      goal.linear() = qa.slerp(a, qb).toRotationMatrix();
      goal.translation() = (1 - a) * from.translation() + a * to.translation();
      for (int it = 0; it < 8; ++it) {
        const Vector6 e = detail::pose_error(arm.forward(q), goal);
        if (e.norm() < 1e-7) break;
        cod.compute(arm.jacobian(q));
        q += cod.solve(e);
      }
      const double sm = sigma_min(arm.jacobian(q));
      r.sigma_min = std::min(r.sigma_min, sm);
      if (sm < sigma_floor) {
        r.reachable = false;
        r.why = "singular";
        return r;
      }
      for (int j = 0; j < 7; ++j)
        if (std::abs(q(j) - q_before(j)) > m.qdot_max[j] * dt) {
          r.reachable = false;
          r.joint = j;
          r.why = "joint speed";
          return r;
        }
      for (int j = 0; j < 7; ++j)
        if (q(j) < lo(j) || q(j) > hi(j)) {
          r.reachable = false;
          r.joint = j;
          r.why = "joint limit";
          return r;
        }
      if (detail::pose_error(arm.forward(q), goal).norm() > 1e-5) {
        r.reachable = false;
        r.why = "pose not reached";
        return r;
      }
    }
    from = to;
  }
  return r;
}

/// The task's poses from the start pose T0: landed (z onto normal_in by the smallest rotation,
/// the tip `press` [m] beyond the start along normal_in), slid by `slide_probe` [m] (probe x, y)
/// and twisted by `twist` [rad] about the probe axis.
inline std::vector<Eigen::Isometry3d> task_poses(const Eigen::Isometry3d& T0, const Eigen::Vector3d& normal_in,
                                                 double press, const Eigen::Vector2d& slide_probe, double twist) {
  std::vector<Eigen::Isometry3d> p;
  Eigen::Isometry3d T = T0;
  T.linear() = Eigen::Quaterniond::FromTwoVectors(T0.linear().col(2), normal_in).toRotationMatrix() * T0.linear();
  T.translation() = T0.translation() + press * normal_in;
  p.push_back(T);
  T.translation() += T.linear() * Eigen::Vector3d(slide_probe.x(), slide_probe.y(), 0.0);
  p.push_back(T);
  T.linear() = T.linear() * Eigen::AngleAxisd(twist, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.push_back(T);
  return p;
}


/// Whether the tip can be moved from base_T_tip(q0) to `goal` with every joint `margin` [rad]
/// inside its limits (the aligned pose of a start, as the settling goal counts them): the pose
/// interpolated in `steps` steps (slerp, straight line), each solved by KDL's own joint-limited
/// Newton solver (ChainIkSolverPos_NR_JL) seeded at the previous step's joints, so the solution
/// stays on the start's branch instead of jumping to another one far away in joint space. A
/// joint that starts inside its margin may stay there. Singular poses on the way do not count
/// against it (Newton steps through them; the library slows there by design).
inline bool pose_reachable(const asee::RobotModel& m, const Eigen::Isometry3d& flange_T_tip, const Vector7& q0,
                           const Eigen::Isometry3d& goal, double margin, int steps = 100) {
  const KDL::Chain chain = arm_chain(flange_T_tip);
  KDL::JntArray lo(7), hi(7), q(7), out(7);
  for (int j = 0; j < 7; ++j) {
    lo(j) = std::min(q0(j), m.q_min[j] + margin);
    hi(j) = std::max(q0(j), m.q_max[j] - margin);
    q(j) = q0(j);
  }
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainIkSolverVel_pinv vel(chain);
  KDL::ChainIkSolverPos_NR_JL ik(chain, lo, hi, fk, vel, 200, 1e-7);
  KDL::Frame F0;
  fk.JntToCart(q, F0);
  const Eigen::Isometry3d from = from_kdl(F0);
  const Eigen::Quaterniond qa(from.linear()), qb(goal.linear());
  for (int k = 1; k <= steps; ++k) {
    const double a = double(k) / steps;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = qa.slerp(a, qb).toRotationMatrix();
    T.translation() = (1 - a) * from.translation() + a * goal.translation();
    const KDL::Frame target = to_kdl(T);
    if (ik.CartToJnt(q, target, out) < 0) return false;
    KDL::Frame F;
    fk.JntToCart(out, F);
    const KDL::Twist e = KDL::diff(F, target);
    if (!(e.vel.Norm() + e.rot.Norm() < 1e-5)) return false;
    q = out;
  }
  return true;
}

}  // namespace asee_test::safety
