// SPDX-License-Identifier: MIT
// Pieces of the Franka example on their own: the perception mailbox under concurrency, the
// command line, and the RobotState conversions (force sign and frame, EE frame, start checks).
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include <gtest/gtest.h>

#include "asee/core/asee2_rig.hpp"
#include "asee_franka/options.hpp"
#include "asee/session/perception_mailbox.hpp"
#include "asee/io/rig_json.hpp"
#include "asee_franka/prepare_robot.hpp"
#include "asee_franka/replay_perception.hpp"
#include "asee_franka/robot_state_input.hpp"
#include "support/data_dir.hpp"
#include "test/arm_plant.hpp"

namespace {

using asee::PerceptionSnapshot;

// Every field of snapshot k carries k: a torn read (parts of two snapshots) shows up.
PerceptionSnapshot snapshot_of(std::uint64_t k) {
  PerceptionSnapshot s;
  s.frame = k;
  s.cam1_stamp = s.cam2_stamp = double(k);
  s.result.near_dz = float(k % 100000);
  s.result.counts.cam1_in = s.result.counts.after_outlier_removal = k;
  s.result.estimate.points_in_roi = k;
  s.result.timings.total = double(k);
  return s;
}
bool consistent(const PerceptionSnapshot& s) {
  const std::uint64_t k = s.frame;
  return s.cam1_stamp == double(k) && s.cam2_stamp == double(k) && s.result.near_dz == float(k % 100000) &&
         s.result.counts.cam1_in == k && s.result.counts.after_outlier_removal == k &&
         s.result.estimate.points_in_roi == k && s.result.timings.total == double(k);
}

TEST(Mailbox, ReaderSeesWholeSnapshotsInOrderAndTheLastOne) {
  static asee::PerceptionMailbox box;
  constexpr std::uint64_t kFrames = 200000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t k = 1; k <= kFrames; ++k) box.publish(snapshot_of(k));
    done = true;
  });
  PerceptionSnapshot s;
  std::uint64_t last = 0, reads = 0, torn = 0, backwards = 0;
  for (;;) {
    const bool finished = done.load();
    while (box.read(s)) {
      ++reads;
      if (!consistent(s)) ++torn;
      if (s.frame <= last) ++backwards;
      last = s.frame;
    }
    if (finished) break;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(last, kFrames);  // the newest value is never lost
  EXPECT_GT(reads, 0u);
  EXPECT_FALSE(box.read(s));  // nothing new
}

// The replay thread publishes exactly what the library's pipeline computes on the captures.
TEST(Replay, PublishesThePipelinesResultOnTheCaptures) {
  const auto c1 = asee_data_path("asee2/cam1_pcd.npy"), c2 = asee_data_path("asee2/cam2_pcd.npy");
  const auto rig_path = asee_data_path("asee2/rig.json");
  if (!c1 || !c2 || !rig_path) GTEST_SKIP() << asee_data_skip_reason("asee2/cam1_pcd.npy, cam2_pcd.npy, rig.json");
  asee::io::RigConfig rig;
  ASSERT_TRUE(asee::io::read_rig_json_file(*rig_path, rig).ok);

  asee::PerceptionMailbox box;
  asee_franka::ReplayPerception replay(box, [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  });
  ASSERT_EQ(replay.pipeline.set_rig(rig.cam1_T_cam2, rig.cam1_T_probe), asee::Status::kOk);
  std::string err;
  ASSERT_TRUE(replay.load({*c1}, {*c2}, err)) << err;
  EXPECT_FALSE(replay.load({*c1}, {*c2, *c2}, err));
  ASSERT_TRUE(replay.load({*c1}, {*c2}, err)) << err;

  asee::PerceptionPipeline<> direct;
  ASSERT_EQ(direct.set_rig(rig.cam1_T_cam2, rig.cam1_T_probe), asee::Status::kOk);
  asee::io::CloudData d1, d2;
  ASSERT_TRUE(asee::io::read_cloud_file(*c1, d1).ok);
  ASSERT_TRUE(asee::io::read_cloud_file(*c2, d2).ok);
  const asee::PerceptionResult expected = direct.process(d1.points, d2.points);
  ASSERT_TRUE(expected.estimate.valid());

  replay.start(30.0);
  PerceptionSnapshot s;
  bool got = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (!(got = box.read(s)) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  replay.stop();
  ASSERT_TRUE(got);
  EXPECT_EQ(s.frame, 1u);
  EXPECT_TRUE(std::isfinite(s.cam1_stamp));
  EXPECT_TRUE(std::isfinite(s.cam2_stamp));
  EXPECT_EQ(s.result.estimate.status, expected.estimate.status);
  EXPECT_EQ(s.result.estimate.normal_probe, expected.estimate.normal_probe);  // same code, same bits
  EXPECT_EQ(s.result.near_dz, expected.near_dz);
  EXPECT_EQ(s.result.counts.after_outlier_removal, expected.counts.after_outlier_removal);
}

// ---- command line ----------------------------------------------------------------------------
bool parse(std::vector<const char*> args, asee_franka::Options& o, std::string& err) {
  args.insert(args.begin(), "asee_franka");
  return asee_franka::parse_options(int(args.size()), args.data(), o, err);
}

TEST(Options, GoodCommandLine) {
  asee_franka::Options o;
  std::string err;
  ASSERT_TRUE(parse({"--ip", "172.16.0.2", "--robot", "fr3", "--path", "joint", "--cam1", "a.npy", "--cam1", "b.npy",
                     "--cam2", "c.npy", "--cam2", "d.npy", "--travel-box", "0.1"},
                    o, err))
      << err;
  EXPECT_EQ(o.ip, "172.16.0.2");
  EXPECT_STREQ(o.robot.name, "fr3");
  EXPECT_EQ(o.path, asee::CommandPath::kJointVelocity);
  EXPECT_EQ(o.cam1.size(), 2u);
  EXPECT_EQ(o.cam2.size(), 2u);
  EXPECT_DOUBLE_EQ(o.session.travel_box, 0.1);
  EXPECT_EQ(o.session.path, asee::CommandPath::kJointVelocity);
  EXPECT_DOUBLE_EQ(o.replay_rate, 30.0);
}

TEST(Options, BadCommandLinesNameTheProblem) {
  const std::vector<std::pair<std::vector<const char*>, std::string>> cases = {
      {{"--cam1", "a.npy"}, "--ip ADDRESS is required"},
      {{"--ip", "x"}, "--cam1 FILE is required"},
      {{"--ip", "x", "--cam1", "a", "--robot", "ur5"}, "--robot: must be 'panda' or 'fr3', got 'ur5'"},
      {{"--ip", "x", "--cam1", "a", "--path", "pose"}, "--path: must be 'cartesian' or 'joint', got 'pose'"},
      {{"--ip"}, "--ip: 1 required"},
      {{"--ip", "x", "stray"}, "unexpected argument 'stray'"},
      {{"--ip", "x", "--cam1", "a", "--replay-rate", "0"}, "--replay-rate: expects a number in"},
      {{"--ip", "x", "--cam1", "a", "--cam2", "b", "--cam2", "c"}, "--cam2 given 2 times, --cam1 1 times"},
  };
  for (const auto& c : cases) {
    asee_franka::Options o;
    std::string err;
    EXPECT_FALSE(parse(c.first, o, err)) << c.second;
    EXPECT_NE(err.find(c.second), std::string::npos) << "got: " << err;
    EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  }
}

// ---- RobotState conversions ------------------------------------------------------------------
franka::RobotState state_at(const asee_franka_test::Vector7& q, const Eigen::Isometry3d& F_T_EE,
                            const Eigen::Isometry3d& EE_T_K) {
  franka::RobotState s;
  for (int i = 0; i < 7; ++i) s.q[i] = q(i);
  const asee::SerialKinematics<double> kin(asee::franka_kinematics(), F_T_EE);
  Eigen::Isometry3d T;
  kin.forward(q, T);
  s.O_T_EE = asee_franka::column_major_of(T);
  s.F_T_EE = asee_franka::column_major_of(F_T_EE);
  s.F_T_NE = s.F_T_EE;
  s.EE_T_K = asee_franka::column_major_of(EE_T_K);
  s.robot_mode = franka::RobotMode::kIdle;
  s.K_F_ext_hat_K = {0.01, -0.02, 0.03, 0, 0, 0};
  return s;
}

// libfranka reports the force the robot applies on the environment; pressing along probe +z
// is +z in K when K = EE = probe tip, and the frame rotation is applied otherwise.
TEST(RobotStateInput, ForceAlongProbeZHasAseesSign) {
  const Eigen::Isometry3d F_T_probe = asee::asee2::flange_T_probe<double>();
  franka::RobotState s = state_at(asee_franka_test::ready_pose(), F_T_probe, Eigen::Isometry3d::Identity());
  s.K_F_ext_hat_K = {0.1, -0.2, 3.5, 0.01, 0.02, 0.0};
  EXPECT_NEAR(asee_franka::force_along_probe_z(s, asee_franka::probe_R_K(s, F_T_probe)), 3.5, 1e-12);
  // K turned half a turn about x: K's z is the probe's -z.
  Eigen::Isometry3d flip = Eigen::Isometry3d::Identity();
  flip.rotate(Eigen::AngleAxisd(3.14159265358979, Eigen::Vector3d::UnitX()));
  s = state_at(asee_franka_test::ready_pose(), F_T_probe, flip);
  s.K_F_ext_hat_K = {0.0, 0.0, -3.5, 0, 0, 0};
  EXPECT_NEAR(asee_franka::force_along_probe_z(s, asee_franka::probe_R_K(s, F_T_probe)), 3.5, 1e-9);
  // libfranka's singular fallback (all zero) is no reading.
  s.K_F_ext_hat_K = {};
  EXPECT_TRUE(std::isnan(asee_franka::force_along_probe_z(s, asee_franka::probe_R_K(s, F_T_probe))));
}

TEST(RobotStateInput, SetEeMakesTheProbeTheEndEffector) {
  Eigen::Isometry3d F_T_NE = Eigen::Isometry3d::Identity();  // Franka Hand
  F_T_NE.translate(Eigen::Vector3d(0, 0, 0.1034));
  F_T_NE.rotate(Eigen::AngleAxisd(-0.785398163397448, Eigen::Vector3d::UnitZ()));
  franka::RobotState s;
  s.F_T_NE = asee_franka::column_major_of(F_T_NE);
  const Eigen::Isometry3d F_T_probe = asee::asee2::flange_T_probe<double>();
  const Eigen::Isometry3d F_T_EE = F_T_NE * asee_franka::pose_of(asee_franka::ne_T_ee_for_probe(s, F_T_probe));
  EXPECT_TRUE(F_T_EE.isApprox(F_T_probe, 1e-12));
}

TEST(RobotStateInput, StartupChecks) {
  const asee::RobotModel m = asee::panda_model();
  const Eigen::Isometry3d F_T_probe = asee::asee2::flange_T_probe<double>();
  const asee_franka::StartupSettings set;
  const auto q = asee_franka_test::ready_pose();
  franka::RobotState s = state_at(q, F_T_probe, Eigen::Isometry3d::Identity());
  asee_franka::StartupReport r = asee_franka::check_startup_state(s, m, F_T_probe, set);
  EXPECT_TRUE(r.ok) << r.error;
  EXPECT_LT(r.position_error, 1e-12);

  // 2 mm off along the probe: the EE in Desk is not the probe.
  Eigen::Isometry3d off = F_T_probe;
  off.translate(Eigen::Vector3d(0, 0, 0.002));
  s = state_at(q, off, Eigen::Isometry3d::Identity());
  r = asee_franka::check_startup_state(s, m, F_T_probe, set);
  EXPECT_FALSE(r.ok);
  EXPECT_NEAR(r.position_error, 0.002, 1e-9);
  EXPECT_NE(r.error.find("not asee's probe tip"), std::string::npos) << r.error;

  s = state_at(q, F_T_probe, Eigen::Isometry3d::Identity());
  s.K_F_ext_hat_K = {0, 0, 2.0, 0, 0, 0};  // load not set
  r = asee_franka::check_startup_state(s, m, F_T_probe, set);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("force along the probe at rest is 2.00 N"), std::string::npos) << r.error;

  s = state_at(q, F_T_probe, Eigen::Isometry3d::Identity());
  s.robot_mode = franka::RobotMode::kReflex;
  r = asee_franka::check_startup_state(s, m, F_T_probe, set);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("not idle"), std::string::npos) << r.error;
}

}  // namespace
