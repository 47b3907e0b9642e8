// SPDX-License-Identifier: MIT
// FR3: asee's 1 kHz JointSpaceShaper (fr3_model()) against libfranka 0.21.2's own rate limiter
// (rate_limiting.{h,cpp} of the FR3 release, compiled into this binary alone; never linked
// with libfranka 0.9.2, which defines the same symbols). A command the robot-side limiter
// would change is a command the robot would not execute as sent; every 1 ms command must be a
// fixed point of franka::limitRate within 1e-9:
//   Cartesian path: limitRate(kMaxTranslational*, kMaxRotational*, cmd, last cmd, last acc)
//   joint path:     limitRate(upper(q), lower(q), kMaxJointAcceleration, kMaxJointJerk, ...)
// with two sets of FR3 position-dependent joint velocity bounds:
//   "libfranka":  computeUpper/LowerLimitsJointVelocity(q) of 0.21.2 (deprecated there in
//                 favour of Robot::get*JointVelocityLimits, which asks the robot), and
//   "model":      RobotModel::qdot_upper/qdot_lower(q) of robot_model.hpp (the data sheet's
//                 formula with fr3_model()'s constants), less the same kJointVelocityLimitsTolerance;
// ModelBoundsAreLibfrankaBounds checks that the two agree.
// q is the position the command is sent at (robot_state.q_d, the last commanded position).
// The robot side integrates a Cartesian command with the undamped minimum-norm inverse
// (arm_plant.hpp); its joint velocities must satisfy the conditions the robot derives from
// inverse kinematics too (position-dependent velocity bounds, acceleration <= 10 rad/s^2).
// Targets: 30 Hz steps of tip twists up to the controller's limits (0.05 m/s, 1 rad/s),
// reversals, stops, and joint-space targets (the return home), from several poses; seeded,
// the number of random programs per pose from ASEE_TEST_SEEDS.
#include <franka/rate_limiting.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "asee/control/joint_space_shaper.hpp"
#include "asee/core/asee2_rig.hpp"
#include "asee/robot/robot_model.hpp"
#include "test/arm_plant.hpp"

namespace {

using asee::CommandPath;
using asee_franka_test::ArmPlant;
using asee_franka_test::Vector6;
using asee_franka_test::Vector7;
using Array6 = std::array<double, 6>;
using Array7 = std::array<double, 7>;

constexpr double kFixedPointTol = 1e-9;
constexpr double kDt = 0.001;  // [s]

template <int N>
std::array<double, N> to_array(const Eigen::Matrix<double, N, 1>& v) {
  std::array<double, N> a{};
  for (int i = 0; i < N; ++i) a[i] = v(i);
  return a;
}

template <std::size_t N>
double max_abs_diff(const std::array<double, N>& a, const std::array<double, N>& b) {
  double m = 0;
  for (std::size_t i = 0; i < N; ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

// ---- the two sets of FR3 joint velocity bounds ----------------------------------------------
// 0.21.2 marks these [[deprecated]] (the robot reports its bounds from system image 5.9 on);
// they are the formula Franka shipped, so they stay an oracle here.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
Array7 libfranka_upper(const Array7& q) { return franka::computeUpperLimitsJointVelocity(q); }
Array7 libfranka_lower(const Array7& q) { return franka::computeLowerLimitsJointVelocity(q); }
#pragma GCC diagnostic pop

Array7 model_upper(const asee::RobotModel& m, const Array7& q) {
  Array7 u{};
  for (int i = 0; i < 7; ++i) u[i] = m.qdot_upper(i, q[i]) - franka::kJointVelocityLimitsTolerance[i];
  return u;
}
Array7 model_lower(const asee::RobotModel& m, const Array7& q) {
  Array7 l{};
  for (int i = 0; i < 7; ++i) l[i] = m.qdot_lower(i, q[i]) + franka::kJointVelocityLimitsTolerance[i];
  return l;
}

// ---- target programs -------------------------------------------------------------------------
enum class TargetKind { kTwist, kJoint };
struct Segment {
  TargetKind kind = TargetKind::kTwist;
  Vector6 twist = Vector6::Zero();  // [m/s; rad/s], base frame, tip velocity
  Vector7 qdot = Vector7::Zero();   // [rad/s]
  bool toward_home = false;         // joint target recomputed each 30 Hz tick: 1/s (q_home - q), capped
  int ticks = 0;                    // [ms]
};

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Vector3d v(n(rng), n(rng), n(rng));
  return v.normalized();
}

// About `seconds` of 30 Hz-held targets: twist steps (half of them at the controller's full
// 0.05 m/s and 1 rad/s), reversals of the last twist, stops, random joint targets and the
// return home (1/s gain, 0.3 rad/s cap: the workflow's defaults).
std::vector<Segment> random_program(std::mt19937_64& rng, double seconds) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> frames(1, 12);  // 33 ms .. 0.4 s
  std::vector<Segment> p;
  int total = 0;
  Vector6 last = Vector6::Zero();
  while (total < int(seconds * 1000)) {
    Segment s;
    const double r = u(rng);
    if (r < 0.45) {
      const bool full = u(rng) < 0.5;
      s.twist.head<3>() = random_unit(rng) * (full ? 0.05 : 0.05 * u(rng));
      s.twist.tail<3>() = random_unit(rng) * (full ? 1.0 : u(rng));
      last = s.twist;
    } else if (r < 0.65) {
      s.twist = -last;  // reversal
      last = s.twist;
    } else if (r < 0.75) {
      s.twist.setZero();  // stop
    } else if (r < 0.9) {
      s.kind = TargetKind::kJoint;
      for (int i = 0; i < 7; ++i) s.qdot(i) = 0.3 * (2 * u(rng) - 1);
    } else {
      s.kind = TargetKind::kJoint;
      s.toward_home = true;
    }
    s.ticks = 33 * frames(rng);
    total += s.ticks;
    p.push_back(s);
  }
  return p;
}

// ---- one streamed run ------------------------------------------------------------------------
struct Tally {
  long cartesian_commands = 0, joint_commands = 0;
  double worst_cartesian = 0;        // max |limitRate(cmd) - cmd| [m/s or rad/s]
  double worst_joint_libfranka = 0;  // joint path, libfranka 0.21.2 bounds [rad/s]
  double worst_joint_model = 0;      // joint path, robot_model.hpp bounds [rad/s]
  long cartesian_changed = 0, joint_changed_libfranka = 0, joint_changed_model = 0;
  // Cartesian path, the robot's inverse kinematics: how far outside the bounds [rad/s], [rad/s^2]
  double ik_velocity_excess_libfranka = 0, ik_velocity_excess_model = 0, ik_max_acc = 0;
  std::string first_failure;
};

struct StreamRun {
  std::string name;
  Vector7 q0;
  CommandPath path;
  std::vector<Segment> program;
};

void note_failure(Tally& t, const StreamRun& run, long tick, const char* what, double dev, const Vector7& q,
                  const std::string& cmd) {
  if (!t.first_failure.empty()) return;
  char b[512];
  std::snprintf(b, sizeof b, "%s: tick %ld: %s changed by %.3g; q = [%.4f %.4f %.4f %.4f %.4f %.4f %.4f]; cmd = %s",
                run.name.c_str(), tick, what, dev, q(0), q(1), q(2), q(3), q(4), q(5), q(6), cmd.c_str());
  t.first_failure = b;
}

template <std::size_t N>
std::string fmt(const std::array<double, N>& a) {
  std::string s = "[";
  char b[32];
  for (std::size_t i = 0; i < N; ++i) {
    std::snprintf(b, sizeof b, "%s%.9g", i ? " " : "", a[i]);
    s += b;
  }
  return s + "]";
}

// Streams the run; returns the final joint positions.
Vector7 stream(const StreamRun& run, Tally& t) {
  const asee::RobotModel model = asee::fr3_model();
  const Eigen::Isometry3d flange_T_probe = asee::asee2::flange_T_probe<double>();
  asee::ProbeControllerSettings<double> arm_setup;  // the arm, the tool and the path, set once
  arm_setup.robot = model;
  arm_setup.flange_T_probe = flange_T_probe;
  arm_setup.path = run.path;
  asee::JointSpaceShaper<double> shaper(arm_setup, asee::JointShaperSettings{});
  ArmPlant arm(flange_T_probe, run.q0);
  const Vector7 q_home = asee_franka_test::ready_pose();

  Array6 last_x{}, last_dx{};   // robot's O_dP_EE_c, O_ddP_EE_c
  Array7 last_v{}, last_a{};    // robot's dq_d, ddq_d
  Vector7 last_ik = Vector7::Zero();
  long tick = 0;
  for (const Segment& s : run.program) {
    for (int k = 0; k < s.ticks; ++k, ++tick) {
      if (k % 33 == 0) {  // the 30 Hz controller's new target
        if (s.kind == TargetKind::kTwist) {
          shaper.set_target_tip_twist(s.twist);
        } else if (s.toward_home) {
          Vector7 qd = q_home - arm.q();
          const double m = qd.cwiseAbs().maxCoeff();
          if (m > 0.3) qd *= 0.3 / m;
          shaper.set_target_qdot(qd);
        } else {
          shaper.set_target_qdot(s.qdot);
        }
      }
      const Array7 q = to_array<7>(arm.q());
      asee::JointShaperOutput out;
      shaper.step(arm.q(), out);
      if (run.path == CommandPath::kCartesianVelocity) {
        const Array6 cmd = to_array<6>(out.tip_twist_base);
        EXPECT_TRUE(out.tip_twist_base.allFinite()) << run.name << " tick " << tick;
        if (!out.tip_twist_base.allFinite()) return arm.q();
        const Array6 lim = franka::limitRate(franka::kMaxTranslationalVelocity, franka::kMaxTranslationalAcceleration,
                                             franka::kMaxTranslationalJerk, franka::kMaxRotationalVelocity,
                                             franka::kMaxRotationalAcceleration, franka::kMaxRotationalJerk, cmd,
                                             last_x, last_dx);
        const double dev = max_abs_diff(lim, cmd);
        ++t.cartesian_commands;
        t.worst_cartesian = std::max(t.worst_cartesian, dev);
        if (dev > kFixedPointTol) {
          ++t.cartesian_changed;
          note_failure(t, run, tick, "Cartesian command", dev, arm.q(), fmt(cmd));
        }
        // The robot's inverse kinematics of the command: necessary joint conditions.
        const Vector7 qd = arm.joint_velocity_of(out.tip_twist_base);
        const Array7 up_l = libfranka_upper(q), lo_l = libfranka_lower(q);
        const Array7 up_m = model_upper(model, q), lo_m = model_lower(model, q);
        for (int i = 0; i < 7; ++i) {
          t.ik_velocity_excess_libfranka =
              std::max({t.ik_velocity_excess_libfranka, qd(i) - up_l[i], lo_l[i] - qd(i)});
          t.ik_velocity_excess_model = std::max({t.ik_velocity_excess_model, qd(i) - up_m[i], lo_m[i] - qd(i)});
        }
        if (tick > 0) t.ik_max_acc = std::max(t.ik_max_acc, ((qd - last_ik) / kDt).cwiseAbs().maxCoeff());
        last_ik = qd;
        for (int i = 0; i < 6; ++i) {
          last_dx[i] = (cmd[i] - last_x[i]) / kDt;
          last_x[i] = cmd[i];
        }
        arm.apply_joint_velocity(qd, kDt);
      } else {
        const Array7 cmd = to_array<7>(out.qdot);
        EXPECT_TRUE(out.qdot.allFinite()) << run.name << " tick " << tick;
        if (!out.qdot.allFinite()) return arm.q();
        const Array7 lim_l = franka::limitRate(libfranka_upper(q), libfranka_lower(q), franka::kMaxJointAcceleration,
                                               franka::kMaxJointJerk, cmd, last_v, last_a);
        const Array7 lim_m = franka::limitRate(model_upper(model, q), model_lower(model, q),
                                               franka::kMaxJointAcceleration, franka::kMaxJointJerk, cmd, last_v,
                                               last_a);
        const double dl = max_abs_diff(lim_l, cmd), dm = max_abs_diff(lim_m, cmd);
        ++t.joint_commands;
        t.worst_joint_libfranka = std::max(t.worst_joint_libfranka, dl);
        t.worst_joint_model = std::max(t.worst_joint_model, dm);
        if (dl > kFixedPointTol) {
          ++t.joint_changed_libfranka;
          note_failure(t, run, tick, "joint command (libfranka bounds)", dl, arm.q(), fmt(cmd));
        }
        if (dm > kFixedPointTol) {
          ++t.joint_changed_model;
          note_failure(t, run, tick, "joint command (model bounds)", dm, arm.q(), fmt(cmd));
        }
        for (int i = 0; i < 7; ++i) {
          last_a[i] = (cmd[i] - last_v[i]) / kDt;
          last_v[i] = cmd[i];
        }
        arm.apply_joint_velocity(out.qdot, kDt);
      }
    }
  }
  return arm.q();
}

// Poses [rad] away from singularities, inside the FR3's joint ranges of both bound sets.
std::vector<std::pair<std::string, Vector7>> poses() {
  return {
      {"ready", asee_franka_test::ready_pose()},
      {"reach_left", (Vector7() << 0.6, 0.1, 0.3, -1.9, -0.2, 2.0, 1.2).finished()},
      {"low_right", (Vector7() << -0.7, 0.4, -0.4, -2.3, 0.4, 2.6, 0.2).finished()},
  };
}

void merge(Tally& t, const Tally& o) {
  t.cartesian_commands += o.cartesian_commands;
  t.joint_commands += o.joint_commands;
  t.worst_cartesian = std::max(t.worst_cartesian, o.worst_cartesian);
  t.worst_joint_libfranka = std::max(t.worst_joint_libfranka, o.worst_joint_libfranka);
  t.worst_joint_model = std::max(t.worst_joint_model, o.worst_joint_model);
  t.cartesian_changed += o.cartesian_changed;
  t.joint_changed_libfranka += o.joint_changed_libfranka;
  t.joint_changed_model += o.joint_changed_model;
  t.ik_velocity_excess_libfranka = std::max(t.ik_velocity_excess_libfranka, o.ik_velocity_excess_libfranka);
  t.ik_velocity_excess_model = std::max(t.ik_velocity_excess_model, o.ik_velocity_excess_model);
  t.ik_max_acc = std::max(t.ik_max_acc, o.ik_max_acc);
  if (t.first_failure.empty()) t.first_failure = o.first_failure;
}

void print(const char* what, const Tally& t) {
  std::printf(
      "[ fr3 ] %s: %ld Cartesian commands, worst |limitRate(cmd) - cmd| = %.3g (%ld changed); "
      "%ld joint commands, worst %.3g with libfranka 0.21.2 bounds (%ld changed), %.3g with robot_model bounds "
      "(%ld changed); Cartesian path IK: worst velocity excess %.3g (libfranka bounds) / %.3g (model), "
      "max |q_ddot| %.3g rad/s^2\n",
      what, t.cartesian_commands, t.worst_cartesian, t.cartesian_changed, t.joint_commands, t.worst_joint_libfranka,
      t.joint_changed_libfranka, t.worst_joint_model, t.joint_changed_model, t.ik_velocity_excess_libfranka,
      t.ik_velocity_excess_model, t.ik_max_acc);
}

int programs_per_pose() {
  const char* e = std::getenv("ASEE_TEST_SEEDS");
  const int n = e ? std::atoi(e) : 0;
  return n > 0 ? n : 2;
}

std::vector<StreamRun> random_runs(CommandPath path) {
  std::vector<StreamRun> runs;
  int p = 0;
  for (const auto& pose : poses()) {
    for (int i = 0; i < programs_per_pose(); ++i, ++p) {
      std::mt19937_64 rng(0xF3A5EEULL * 31 + static_cast<std::uint64_t>(p) * 7919 +
                          (path == CommandPath::kJointVelocity ? 1 : 0));
      runs.push_back({pose.first + "/" + asee::to_string(path) + "/program " + std::to_string(i), pose.second, path,
                      random_program(rng, 5.0)});
    }
  }
  return runs;
}

// fr3_model()'s position-dependent bounds against libfranka 0.21.2's own functions, one joint
// at a time (the others at mid-range): over its range and 0.1 rad beyond (100001 positions,
// step < 6.3e-5 rad), densely across each zero-speed band, q_max - qdot_offset^2 / (2 qddot_dec)
// .. q_max and its mirror at q_min, from three band widths inside to one outside (20001
// positions, step 0.7-2.3e-6 rad), and at every kink and limit with its neighbouring doubles.
// Both are the data sheet's formula: they agree to within 1e-12 rad/s (numerics), and the model's
// bound, less libfranka's tolerance as its functions subtract it, is never above libfranka's upper
// bound nor below its lower one, at any position, by any amount.
TEST(fr3_rate_limiting, ModelBoundsAreLibfrankaBounds) {
  const asee::RobotModel m = asee::fr3_model();
  Array7 mid{};
  for (int i = 0; i < 7; ++i) mid[i] = 0.5 * (m.q_min[i] + m.q_max[i]);
  long samples = 0, looser = 0;
  double worst = 0;
  std::string first_looser;
  std::array<long, 7> zero_up{}, zero_lo{};  // samples inside the range where libfranka's bound is 0
  const auto check = [&](int i, double x) {
    Array7 q = mid;
    q[i] = x;
    const double mu = model_upper(m, q)[i], ml = model_lower(m, q)[i];
    const double lu = libfranka_upper(q)[i], ll = libfranka_lower(q)[i];
    const double tol = franka::kJointVelocityLimitsTolerance[i];
    worst = std::max({worst, std::fabs(mu - lu), std::fabs(ml - ll)});
    if (mu > lu || ml < ll) {
      if (first_looser.empty())
        first_looser = "joint " + std::to_string(i + 1) + " at q = " + std::to_string(x) + ": model [" +
                       std::to_string(ml) + ", " + std::to_string(mu) + "], libfranka [" + std::to_string(ll) + ", " +
                       std::to_string(lu) + "]";
      ++looser;
    }
    if (lu == -tol && x <= m.q_max[i]) ++zero_up[i];
    if (ll == tol && x >= m.q_min[i]) ++zero_lo[i];
    ++samples;
  };
  const auto sweep = [&](int i, double from, double to, int n) {
    for (int k = 0; k < n; ++k) check(i, from + (to - from) * k / (n - 1));
  };
  for (int i = 0; i < 7; ++i) {
    const double band = m.qdot_offset[i] * m.qdot_offset[i] / (2.0 * m.qddot_dec[i]);  // zero-speed width [rad]
    // Where the bound leaves qdot_max: -qdot_offset + sqrt(2 qddot_dec d) = qdot_max.
    const double top = m.qdot_max[i] + m.qdot_offset[i];
    const double kink = top * top / (2.0 * m.qddot_dec[i]);
    sweep(i, m.q_min[i] - 0.1, m.q_max[i] + 0.1, 100001);
    sweep(i, m.q_max[i] - 3 * band, m.q_max[i] + band, 20001);
    sweep(i, m.q_min[i] - band, m.q_min[i] + 3 * band, 20001);
    for (double x : {m.q_max[i], m.q_max[i] - band, m.q_max[i] - kink, m.q_min[i], m.q_min[i] + band,
                     m.q_min[i] + kink}) {
      check(i, std::nextafter(x, -1e9));
      check(i, x);
      check(i, std::nextafter(x, 1e9));
    }
  }
  std::printf("[ fr3 ] robot_model vs libfranka 0.21.2 bounds at %ld positions: worst |difference| %.3g rad/s, "
              "%ld looser; zero-speed samples per joint (upper / lower):",
              samples, worst, looser);
  for (int i = 0; i < 7; ++i) std::printf(" %ld/%ld", zero_up[i], zero_lo[i]);
  std::printf("\n");
  EXPECT_LE(worst, 1e-12);
  EXPECT_EQ(looser, 0) << first_looser;
  for (int i = 0; i < 7; ++i) {  // the sweep did sample each band densely
    EXPECT_GE(zero_up[i], 4000) << "joint " << i + 1;
    EXPECT_GE(zero_lo[i], 4000) << "joint " << i + 1;
  }
}

TEST(fr3_rate_limiting, CartesianPathCommandsAreFixedPoints) {
  Tally t;
  for (const StreamRun& r : random_runs(CommandPath::kCartesianVelocity)) {
    stream(r, t);
    if (HasFatalFailure()) return;
  }
  print("Cartesian path, random programs", t);
  EXPECT_GT(t.cartesian_commands, 25000);
  EXPECT_EQ(t.cartesian_changed, 0) << t.first_failure;
  EXPECT_LE(t.worst_cartesian, kFixedPointTol);
  // What the robot's own inverse makes of the commands.
  EXPECT_LE(t.ik_velocity_excess_libfranka, 0.0);
  EXPECT_LE(t.ik_velocity_excess_model, 0.0);
  EXPECT_LT(t.ik_max_acc, franka::kMaxJointAcceleration[0]);
}

TEST(fr3_rate_limiting, JointPathCommandsAreFixedPointsWithLibfrankaBounds) {
  Tally t;
  for (const StreamRun& r : random_runs(CommandPath::kJointVelocity)) {
    stream(r, t);
    if (HasFatalFailure()) return;
  }
  print("joint path, random programs", t);
  EXPECT_GT(t.joint_commands, 25000);
  EXPECT_EQ(t.joint_changed_libfranka, 0) << t.first_failure;
  EXPECT_LE(t.worst_joint_libfranka, kFixedPointTol);
  EXPECT_EQ(t.joint_changed_model, 0) << t.first_failure;
  EXPECT_LE(t.worst_joint_model, kFixedPointTol);
}

// Each joint in turn driven toward its upper and its lower limit (joint target 0.3 rad/s for
// 4 s, from 0.25 rad inside the FR3 range that both bound sets allow), on both paths: the
// guard's braking curve must stop the joint where the robot's position-dependent bound still
// admits every command.
TEST(fr3_rate_limiting, JointsDrivenIntoTheirLimits) {
  const asee::RobotModel m = asee::fr3_model();
  Tally t;
  for (CommandPath path : {CommandPath::kJointVelocity, CommandPath::kCartesianVelocity}) {
    for (int j = 0; j < 7; ++j) {
      for (int dir : {+1, -1}) {
        Vector7 q0 = asee_franka_test::ready_pose();
        const double lim = dir > 0 ? m.q_max[j] : m.q_min[j];
        q0(j) = lim - dir * 0.25;
        if (j == 3 && dir > 0) q0(j) = -0.45;  // elbow straight is singular: stay bent
        Segment s;
        s.kind = TargetKind::kJoint;
        s.qdot(j) = 0.3 * dir;
        s.ticks = 4000;
        const std::string name =
            std::string("joint ") + std::to_string(j + 1) + (dir > 0 ? " up" : " down") + "/" + asee::to_string(path);
        StreamRun r{name, q0, path, {s}};
        Tally one;
        const Vector7 q_end = stream(r, one);
        const Array7 q_end_a = to_array<7>(q_end);
        const double bound_there = dir > 0 ? libfranka_upper(q_end_a)[j] : libfranka_lower(q_end_a)[j];
        std::printf("[ fr3 ] %-32s q%d %+.4f -> %+.4f (asee soft limit %+.4f); libfranka 0.21.2 bound there "
                    "%+.4f rad/s; worst change %.3g (libfranka bounds) / %.3g (model bounds) / %.3g (Cartesian)\n",
                    r.name.c_str(), j + 1, q0(j), q_end(j), lim - dir * asee::JointGuardSettings{}.limit_margin,
                    bound_there, one.worst_joint_libfranka, one.worst_joint_model, one.worst_cartesian);
        merge(t, one);
      }
    }
  }
  print("joints driven into their limits", t);
  EXPECT_EQ(t.cartesian_changed, 0) << t.first_failure;
  EXPECT_EQ(t.joint_changed_model, 0) << t.first_failure;
  EXPECT_EQ(t.joint_changed_libfranka, 0) << t.first_failure;
  EXPECT_LE(t.ik_velocity_excess_libfranka, 0.0);
  EXPECT_LE(t.ik_velocity_excess_model, 0.0);
}

}  // namespace
