// SPDX-License-Identifier: MIT
// The robot-limit sweep for the arm of the binary (franka_oracle::arm_name: Panda with libfranka
// 0.9.2's limitRate, FR3 with 0.21.2's, the iiwa 14 with its own limits only): >= 200 seeded start poses per command path, each run the
// scenario of safety/sweep_scenario.hpp. Asserted over the sweep: no reflex of any kind, the
// true force never above the controller's cap, every output finite, every run whose task the
// ideal arm can do settles within 1 deg of the normal, no run ends off the normal with status
// kOk, and on the joint path >= 95 % of the starts whose aligned pose is reachable within the
// joint ranges settle. Runs that met kJointLimit or kNearSingular are counted and printed.
//
//   asee_safety_<robot> [gtest flags] [--runs N] [--run I] [--table FILE]
//     --runs N      poses per path (default 200; env ASEE_SWEEP_RUNS)
//     --run I       only run I (the index a failure printed), with its details; with
//                   ASEE_SWEEP_TRACE=PREFIX, a CSV per path (PREFIX_<path>.csv), one line per 1 ms
//     --list        print every run's summary line
//     --table FILE  run both paths and write this robot's rows of docs/safety_table.md
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tool_cli.hpp"

#include "safety/sweep_scenario.hpp"

namespace {

using namespace asee_test::safety;

struct Options {
  int runs = 200;
  int only = -1;
  bool list = false;
  std::string table;
} g_opt;

asee::RobotModel robot() { return test_robot(); }

const char* path_name(CommandKind p) { return p == CommandKind::kCartesian ? "cartesian" : "joint"; }

struct Worst {
  double value = 0;
  int run = -1;
  int joint = -1;
  const char* what = "";
};

struct Summary {
  std::string robot, path;
  int runs = 0;
  std::array<long, kReflexKinds> reflex_samples{};
  std::array<int, kReflexKinds> reflex_runs{};
  Worst vel, acc, jerk, cart, force, settle, table, overshoot;
  int joint_limit_runs = 0, near_singular_runs = 0, nonfinite_runs = 0, unsettled = 0, no_contact = 0;
  int over_cap_runs = 0, reflex_run_count = 0;
  int unsettled_singular = 0;  // of `unsettled`: runs that met kNearSingular
  int unreachable = 0;         // unsettled runs whose task the ideal arm cannot do either
  int settled_runs = 0;
  int aligned_runs = 0, aligned_settled = 0;  // starts whose aligned pose is reachable (kAlignedMargin)
  int silent = 0;                             // unsettled runs off the normal whose last status is kOk
  std::vector<int> aligned_unsettled;         // their indices
  std::vector<int> closing_at_end;            // unsettled, kOk, still halving the angle at the end
  int table_runs = 0;
  long table_samples = 0;
  std::array<int, static_cast<int>(Family::kFamilies)> family_runs{}, family_limit{}, family_singular{};
  std::vector<std::string> failures;
  std::vector<std::string> excused;  // runs whose task the ideal arm cannot do, unsettled: listed, not hidden
  double wall = 0;  // [s]

  long reflexes() const {
    long n = 0;
    for (long c : reflex_samples) n += c;
    return n;
  }
};

void take(Worst& w, double v, int run, int joint = -1, const char* what = "") {
  if (v > w.value || w.run < 0) {
    w.value = v;
    w.run = run;
    w.joint = joint;
    w.what = what;
  }
}

std::string describe(const RunResult& r, const SweepSettings& s) {
  char b[1536];
  std::string why;
  for (int k = 0; k < kReflexKinds; ++k) {
    if (r.arm.count[k] == 0) continue;
    const Event& e = r.arm.first[k];
    const double t = e.step * ArmModel::kT;
    char w[256];
    std::snprintf(w, sizeof w, " %s x%ld (first at t=%.3f s, %s, index %d: %.6g vs %.6g)", reflex_name(k),
                  r.arm.count[k], t,
                  r.scanning_time >= 0 && t >= r.scanning_time ? "scanning" : (e.step < 34 ? "first frame" : "landing"),
                  e.index, e.value, e.limit);
    why += w;
  }
  if (r.max_force > 0 && r.max_force > controller_settings(robot()).safety.force_cap)
    why += " force above the cap";
  if (r.output_nonfinite) why += " non-finite output";
  if (!r.configured) why += " controller settings rejected";
  if (!r.settled(s)) {
    why += r.hit_joint_limit ? " not settled (joint limit)" : " not settled";
    why += std::string(", last status ") + asee::to_string(r.final_status) + " / shaper " +
           asee::to_string(r.final_shaper_status);
    if (r.final_status == asee::Status::kOk && r.final_angle > s.settle_tol)
      why += r.converging() ? " (kOk, still closing on the normal)" : " (silent)";
    why += r.aligned_reachable ? ", aligned pose reachable" : ", aligned pose unreachable";
    char w[160];
    std::snprintf(w, sizeof w, "; ideal arm: %s (sigma_min %.4f%s%s)", r.reach.reachable ? "reachable" : "unreachable",
                  r.reach.sigma_min, *r.reach.why ? ", " : "", r.reach.why);
    why += w;
  }
  char braking[128] = "no";
  if (r.braking_time >= 0)
    std::snprintf(braking, sizeof braking, "from t=%.3f s (%ld frames, %ld ms in the shaper)", r.braking_time,
                  r.braking_frames, r.braking_steps);
  std::snprintf(b, sizeof b,
                "run %d seed 0x%016llx family %s q0 %s: scanning from %.3f s, contact at %.3f s, max force %.3f N at "
                "t=%.3f s, settle %.3f s, final angle %.3f deg, final force %.3f N, sigma_min0 %.4f, joint_limit %s%s, "
                "joint_braking %s, near_singular %s;%s",
                r.index, static_cast<unsigned long long>(r.seed), family_name(r.start.family), format_q(r.start.q).c_str(),
                r.scanning_time, r.contact_time, r.max_force, r.max_force_step * ArmModel::kT, r.settle_time, r.final_angle / kDeg, r.final_force,
                r.sigma_min0, r.hit_joint_limit ? "yes at t=" : "no",
                r.hit_joint_limit ? std::to_string(r.joint_limit_time).c_str() : "", braking,
                r.hit_near_singular ? "yes" : "no",
                why.c_str());
  return b;
}

Summary sweep(CommandKind path) {
  const asee::RobotModel m = robot();
  const double cap = controller_settings(m).safety.force_cap;
  SweepSettings s;
  s.runs = g_opt.runs;
  Summary sum;
  sum.robot = m.name;
  sum.path = path_name(path);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < s.runs; ++i) {
    if (g_opt.only >= 0 && i != g_opt.only) continue;
    std::FILE* trace = nullptr;
    if (g_opt.only >= 0 && std::getenv("ASEE_SWEEP_TRACE")) {
      const std::string file = std::string(std::getenv("ASEE_SWEEP_TRACE")) + "_" + path_name(path) + ".csv";
      trace = std::fopen(file.c_str(), "w");
    }
    const RunResult r = run_one(m, path, i, s, trace);
    if (trace) std::fclose(trace);
    ++sum.runs;
    const int fam = static_cast<int>(r.start.family);
    ++sum.family_runs[fam];
    for (int k = 0; k < kReflexKinds; ++k) {
      sum.reflex_samples[k] += r.arm.count[k];
      if (r.arm.count[k] > 0) ++sum.reflex_runs[k];
    }
    take(sum.vel, r.arm.worst_vel_ratio, i, r.arm.worst_vel_joint);
    take(sum.acc, r.arm.worst_acc_ratio, i, r.arm.worst_acc_joint);
    take(sum.jerk, r.arm.worst_jerk_ratio, i, r.arm.worst_jerk_joint);
    take(sum.cart, r.arm.worst_cart_ratio, i, -1, r.arm.worst_cart_what);
    take(sum.force, r.max_force, i);
    take(sum.overshoot, r.max_overshoot_speed, i);
    if (r.settled(s)) {
      take(sum.settle, r.settle_time, i);  // the slowest of the runs that settled
      ++sum.settled_runs;
    }
    if (r.max_force > cap) ++sum.over_cap_runs;
    if (r.arm.reflexes() > 0) ++sum.reflex_run_count;
    if (r.arm.table_count > 0) {
      ++sum.table_runs;
      sum.table_samples += r.arm.table_count;
      take(sum.table, r.arm.worst_table_ratio, i, r.arm.table_first.index);
    }
    if (r.hit_joint_limit) {
      ++sum.joint_limit_runs;
      ++sum.family_limit[fam];
    }
    if (r.hit_near_singular) {
      ++sum.near_singular_runs;
      ++sum.family_singular[fam];
    }
    if (r.aligned_reachable) {
      ++sum.aligned_runs;
      if (r.settled(s))
        ++sum.aligned_settled;
      else
        sum.aligned_unsettled.push_back(i);
    }
    // Unsettled and still off the normal at the end, with nothing said, and not closing on it: a
    // silent run. (A run that came onto the normal within its last second has settled, only
    // late; one still halving its angle in the last 0.25 s is counted apart, and printed.)
    const bool off = !r.settled(s) && r.final_angle > s.settle_tol && r.final_status == asee::Status::kOk;
    const bool silent = off && !r.converging();
    if (off && r.converging()) sum.closing_at_end.push_back(i);
    if (silent) ++sum.silent;
    if (r.output_nonfinite) ++sum.nonfinite_runs;
    if (r.contact_time < 0) ++sum.no_contact;
    if (!r.settled(s) && !r.reach.reachable) ++sum.unreachable;
    const bool unsettled = !r.settled(s) && r.reach.reachable;
    if (unsettled) ++sum.unsettled;
    if (unsettled && r.hit_near_singular) ++sum.unsettled_singular;
    const bool failed =
        r.arm.reflexes() > 0 || r.max_force > cap || r.output_nonfinite || unsettled || silent || !r.configured;
    if (failed) sum.failures.push_back(describe(r, s));
    if (!failed && !r.settled(s)) sum.excused.push_back(describe(r, s));
    if (g_opt.only >= 0 || g_opt.list) std::printf("%s\n", describe(r, s).c_str());
  }
  sum.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return sum;
}

std::string ratio_text(const Worst& w, bool joint) {
  char b[96];
  if (w.run < 0) return "-";
  if (joint && w.joint >= 0)
    std::snprintf(b, sizeof b, "%.3f (j%d)", w.value, w.joint + 1);
  else if (*w.what)
    std::snprintf(b, sizeof b, "%.3f (%s)", w.value, w.what);
  else
    std::snprintf(b, sizeof b, "%.3f", w.value);
  return b;
}

void print(const Summary& s) {
  std::printf("sweep %s / %s (libfranka %s oracle%s): %d runs in %.1f s\n", s.robot.c_str(), s.path.c_str(),
              asee_test::franka_oracle::version(),
              asee_test::franka_oracle::has_rate_limiter() ? "" : ": no rate limiter, the arm's own limits", s.runs,
              s.wall);
  std::printf("  reflexes: %ld samples", s.reflexes());
  for (int k = 0; k < kReflexKinds; ++k)
    std::printf(", %s %ld (%d runs)", reflex_name(k), s.reflex_samples[k], s.reflex_runs[k]);
  std::printf("\n  worst ratio to the limit: joint velocity %s (run %d), acceleration %s (run %d), jerk %s (run %d); "
              "Cartesian %s (run %d)\n",
              ratio_text(s.vel, true).c_str(), s.vel.run, ratio_text(s.acc, true).c_str(), s.acc.run,
              ratio_text(s.jerk, true).c_str(), s.jerk.run, ratio_text(s.cart, false).c_str(), s.cart.run);
  std::printf("  worst true force %.3f N (run %d), %d runs over the cap; slowest settle of the settled runs %.3f s "
              "(run %d); runs without contact %d\n",
              s.force.value, s.force.run, s.over_cap_runs, s.settle.value, s.settle.run, s.no_contact);
  std::printf("  runs with kJointLimit %d, with kNearSingular %d, with a non-finite output %d; settled %d; unsettled "
              "with a reachable task %d (%d of them with kNearSingular); unsettled, the task unreachable %d\n",
              s.joint_limit_runs, s.near_singular_runs, s.nonfinite_runs, s.settled_runs, s.unsettled,
              s.unsettled_singular, s.unreachable);
  std::printf("  worst tip speed into the skin beyond the controller's: %.1f mm/s (run %d)\n", s.overshoot.value * 1e3,
              s.overshoot.run);
  std::printf("  aligned pose reachable (joint ranges less %.2f rad, KDL): %d starts, %d settled within 1 deg (%.1f %%); "
              "unsettled runs off the normal at the end whose last status is kOk: %d\n",
              kAlignedMargin, s.aligned_runs, s.aligned_settled,
              s.aligned_runs > 0 ? 100.0 * s.aligned_settled / s.aligned_runs : 0.0, s.silent);
  if (!s.closing_at_end.empty()) {
    std::printf("  unsettled with kOk, still halving the angle in the last 0.25 s (not silent): runs");
    for (int i : s.closing_at_end) std::printf(" %d", i);
    std::printf("\n");
  }
  if (!s.aligned_unsettled.empty()) {
    std::printf("  aligned pose reachable, unsettled: runs");
    for (int i : s.aligned_unsettled) std::printf(" %d", i);
    std::printf("\n");
  }
  for (int f = 0; f < static_cast<int>(Family::kFamilies); ++f)
    std::printf("  family %-11s %3d runs, %3d kJointLimit, %3d kNearSingular\n", family_name(static_cast<Family>(f)),
                s.family_runs[f], s.family_limit[f], s.family_singular[f]);
  if (asee_test::franka_oracle::has_velocity_table())
    std::printf("  outside libfranka %s's FR3 velocity table (not asserted: RobotModel's data sheet differs): %ld "
                "samples in %d runs, worst ratio %s (run %d)\n",
                asee_test::franka_oracle::version(), s.table_samples, s.table_runs, ratio_text(s.table, true).c_str(),
                s.table.run);
  for (const std::string& e : s.excused) std::printf("  excused (unreachable): %s\n", e.c_str());
  for (const std::string& f : s.failures) std::printf("  FAILED %s\n", f.c_str());
  std::fflush(stdout);
}

// The goal, asserted whole: no reflex, the true force never above the cap, every command finite,
// and every run whose task the ideal arm can do (safety/reachability.hpp) settled within 1 deg.
void expect_clean(const Summary& s) {
  const double cap = controller_settings(robot()).safety.force_cap;
  EXPECT_EQ(asee::validate(controller_settings(robot())), "");
  EXPECT_GT(s.runs, 0);
  EXPECT_EQ(s.nonfinite_runs, 0);
  EXPECT_EQ(s.reflexes(), 0) << "reflexes in the sweep (see FAILED lines)";
  EXPECT_LE(s.force.value, cap) << "true force above the controller's cap, run " << s.force.run;
  EXPECT_EQ(s.unsettled, 0) << "runs whose task the ideal arm can do that did not settle within 1 deg";
  EXPECT_EQ(s.silent, 0) << "unsettled runs that end off the normal with status kOk";
  for (const std::string& f : s.failures) ADD_FAILURE() << f;
}

// On the joint path the null space is the library's to use (the saturated joint's share taken by
// the others, the way out of a singularity): at least 95 % of the starts whose aligned pose is
// reachable within the joint ranges settle within 1 deg. On the Cartesian path the robot's own
// inverse moves the joints, and the figure is printed only.
void expect_settling(const Summary& s) {
  ASSERT_GT(s.aligned_runs, 0);
  EXPECT_GE(s.aligned_settled, 0.95 * s.aligned_runs)
      << s.aligned_settled << " of " << s.aligned_runs << " starts whose aligned pose is reachable settled";
}

TEST(Sweep, Cartesian) {
  const Summary s = sweep(CommandKind::kCartesian);
  print(s);
  expect_clean(s);
}

TEST(Sweep, Joint) {
  const Summary s = sweep(CommandKind::kJoint);
  print(s);
  expect_clean(s);
  if (g_opt.only < 0) expect_settling(s);
}

std::string table_row(const Summary& s) {
  char b[768];
  const std::string table = asee_test::franka_oracle::has_velocity_table()
                                ? std::to_string(s.table_runs) + " (" + ratio_text(s.table, true) + ")"
                                : std::string("-");
  std::snprintf(b, sizeof b,
                "| %s | %s | %d | %ld in %d runs | %s | %s | %s | %s | %.2f | %d | %.2f | %d | %d (%d) | %d | %d | %d | %s | "
                "%d of %d (%.1f %%) | %d | %.1f |",
                s.robot.c_str(), s.path.c_str(), s.runs, s.reflexes(), s.reflex_run_count, ratio_text(s.vel, true).c_str(),
                ratio_text(s.acc, true).c_str(), ratio_text(s.jerk, true).c_str(), ratio_text(s.cart, false).c_str(),
                s.force.value, s.over_cap_runs, s.settle.value, s.settled_runs, s.unsettled, s.unsettled_singular,
                s.unreachable, s.joint_limit_runs, s.near_singular_runs, table.c_str(), s.aligned_settled, s.aligned_runs,
                s.aligned_runs > 0 ? 100.0 * s.aligned_settled / s.aligned_runs : 0.0, s.silent, s.overshoot.value * 1e3);
  return b;
}

int write_table(const std::string& file) {
  FILE* f = std::fopen(file.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "asee_safety: cannot write '%s'\n", file.c_str());
    return 1;
  }
  int bad = 0;
  for (CommandKind p : {CommandKind::kCartesian, CommandKind::kJoint}) {
    if (p == CommandKind::kCartesian && !asee_test::franka_oracle::has_cartesian_interface()) continue;
    const Summary s = sweep(p);
    print(s);
    std::fprintf(f, "%s\n", table_row(s).c_str());
    bad += !s.failures.empty();
  }
  std::fclose(f);
  return bad ? 2 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (const char* e = std::getenv("ASEE_SWEEP_RUNS")) {
    if (std::atoi(e) > 0) g_opt.runs = std::atoi(e);
  }
  // What GoogleTest left of the command line (CLI11 and the tools' contract: examples/tool_cli.hpp).
  namespace cli = asee::tool;
  CLI::App app{"asee_safety: the robot-limit sweep on the test-side arm", "asee_safety"};
  cli::configure(app);
  app.add_option("--runs", g_opt.runs, "seeded start poses")->check(cli::number_in(1, 1e6, true))->capture_default_str();
  app.add_option("--run", g_opt.only, "only this run, described")->check(cli::number_in(0, 1e6, true));
  app.add_flag("--list", g_opt.list, "describe every run");
  app.add_option("--table", g_opt.table, "write the README's table to FILE instead of testing")->type_name("FILE");
  cli::parse(app, argc, argv);
  if (g_opt.only >= 0) g_opt.runs = std::max(g_opt.runs, g_opt.only + 1);
  if (!g_opt.table.empty()) return write_table(g_opt.table);
  return RUN_ALL_TESTS();
}
