// SPDX-License-Identifier: MIT
// The example's 1 kHz callback (ScanLoop) inside franka::Robot::control of libfranka 0.9.2,
// against libfranka's own MockServer (test/mock_server.cpp of the vendor tarball, compiled from
// the extracted tree) on 127.0.0.1: the real client library, its real UDP/TCP protocol, its
// control loop with the defaults a user gets (limit_rate = true, 100 Hz low-pass).
// The server side runs a robot in lock step with the commands (mock_robot.hpp): it integrates
// each received command, presses the probe into a 1 N/mm skin patch, reports the force in
// K_F_ext_hat_K with libfranka's sign, and posts a synthetic perception result every 33 ms
// from its own thread (the perception thread's stand-in).
// Checked for every 1 ms command (Cartesian and joint velocity paths):
//   - finite;
//   - a fixed point of franka::limitRate (0.9.2 Panda constants) within 1e-9, applied exactly as
//     src/control_loop.cpp does: to the low-pass filtered command, with the state's last
//     commanded value and acceleration;
//   - what the server received equals that filtered command (libfranka changed nothing else);
// and for the run: prepare_robot() sets the EE so that O_T_EE matches asee's kinematics, the
// arm holds still at home until the start request, the workflow goes home -> landing ->
// scanning -> returning -> home and ends the motion, the probe aligns with the skin, the
// contact force settles near the 3.5 N reference, and the callback allocates nothing.
#include <franka/exception.h>
#include <franka/lowpass_filter.h>
#include <franka/rate_limiting.h>
#include <franka/robot.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "asee/core/asee2_rig.hpp"
#include "asee/pipeline/pipeline.hpp"
#include "asee_franka/prepare_robot.hpp"
#include "asee_franka/scan_loop.hpp"
#include "mock_server.h"
#include "support/counting_new.hpp"  // the callback's allocations, its thread only
#include "test/mock_robot.hpp"

namespace {

using asee::CommandPath;
using asee::SessionState;
using asee_franka_test::MockRobot;
using asee_franka_test::Vector7;
namespace ri = research_interface::robot;
using Socket = RobotMockServer::Socket;

constexpr double kFixedPointTol = 1e-9;

void send_state(Socket& udp, const ri::RobotState& s) { udp.sendBytes(&s, sizeof s); }

// The skin 15 mm beyond the probe tip at the start pose, its normal tilted 8 deg.
asee_franka_test::SkinSpring skin_below(const Vector7& q0) {
  const asee::SerialKinematics<double> kin(asee::franka_kinematics(), asee::asee2::flange_T_probe<double>());
  Eigen::Isometry3d T;
  kin.forward(q0, T);
  asee_franka_test::SkinSpring s;
  const Eigen::Vector3d z = T.linear().col(2);
  s.point = T.translation() + 0.015 * z;
  s.normal_out = Eigen::AngleAxisd(0.14, T.linear().col(0)) * Eigen::Vector3d(-z);
  s.stiffness = 1000.0;
  return s;
}

/// What the robot side received as SetLoad.
struct LoadRecord {
  bool received = false;
  double mass = 0;
  std::array<double, 3> F_x_Cload{};
  std::array<double, 9> I_load{};
};

// Server script for prepare_robot(): a state, the three setters (and SetLoad when `load` is
// given, recorded there), a state with the new EE.
void serve_prepare(RobotMockServer& server, MockRobot& robot, bool honour_set_ee, std::uint64_t& id,
                   LoadRecord* load = nullptr) {
  server
      .generic([&, honour_set_ee, load](Socket& tcp, Socket& udp) {
        id = server.sequenceNumber();
        send_state(udp, robot.state(++id, ri::RobotMode::kIdle, ri::MotionGeneratorMode::kIdle,
                                    ri::ControllerMode::kJointImpedance));
        server.handleCommand<ri::SetCollisionBehavior>(tcp, [](const ri::SetCollisionBehavior::Request&) {
          return ri::SetCollisionBehavior::Response(ri::SetCollisionBehavior::Status::kSuccess);
        });
        server.handleCommand<ri::SetNEToEE>(tcp, [&](const ri::SetNEToEE::Request& r) {
          if (honour_set_ee) robot.set_ne_T_ee(asee_franka::pose_of(r.NE_T_EE));
          return ri::SetNEToEE::Response(ri::SetNEToEE::Status::kSuccess);
        });
        server.handleCommand<ri::SetEEToK>(tcp, [&](const ri::SetEEToK::Request& r) {
          robot.set_ee_T_k(asee_franka::pose_of(r.EE_T_K));
          return ri::SetEEToK::Response(ri::SetEEToK::Status::kSuccess);
        });
        if (load != nullptr)
          server.handleCommand<ri::SetLoad>(tcp, [load](const ri::SetLoad::Request& r) {
            load->received = true;
            load->mass = r.m_load;
            load->F_x_Cload = r.F_x_Cload;
            load->I_load = r.I_load;
            return ri::SetLoad::Response(ri::SetLoad::Status::kSuccess);
          });
        send_state(udp, robot.state(++id, ri::RobotMode::kIdle, ri::MotionGeneratorMode::kIdle,
                                    ri::ControllerMode::kJointImpedance));
      })
      .spinOnce();
}

struct RunRecord {
  // Indexed by robot message id - first id of the motion.
  std::vector<double> sent_max_abs;      // the filtered command's largest component (what libfranka sends)
  std::vector<std::array<double, 7>> filtered, received;
  std::vector<char> have_filtered, have_received;
  long commands = 0, non_finite = 0, changed = 0;
  double worst_fixed_point = 0;  // max |limitRate(f) - f|
  double worst_filter_change = 0;  // max |f - cmd|: what the 100 Hz low-pass does to the stream
  double t_landing = -1, t_scanning = -1, t_returning = -1, t_end = -1;  // [s] robot time
  double force_at_finish = NAN, true_force_at_finish = NAN;
  double misalignment_at_finish = NAN;  // angle between probe z and the skin's inward normal [rad]
  double max_force = 0;
  double max_idle_command = 0;  // largest command component at home before the start request
  long allocations = 0;
  asee_franka::LoopEnd end = asee_franka::LoopEnd::kRunning;
  std::uint64_t perception_results = 0, control_steps = 0, stale_steps = 0;
  double max_travel = 0;
};

// Fixed-point check of one command, exactly as 0.9.2's ControlLoop::convertMotion processes it.
template <std::size_t N>
void check_command(const std::array<double, N>& cmd, const franka::RobotState& s, RunRecord& r, std::size_t slot) {
  std::array<double, N> f{}, lim{};
  bool finite = true;
  for (double c : cmd) finite = finite && std::isfinite(c);
  ++r.commands;
  if (!finite) {
    ++r.non_finite;
    return;
  }
  if constexpr (N == 6) {
    for (std::size_t i = 0; i < 6; ++i)
      f[i] = franka::lowpassFilter(franka::kDeltaT, cmd[i], s.O_dP_EE_c[i], franka::kDefaultCutoffFrequency);
    lim = franka::limitRate(franka::kMaxTranslationalVelocity, franka::kMaxTranslationalAcceleration,
                            franka::kMaxTranslationalJerk, franka::kMaxRotationalVelocity,
                            franka::kMaxRotationalAcceleration, franka::kMaxRotationalJerk, f, s.O_dP_EE_c,
                            s.O_ddP_EE_c);
  } else {
    for (std::size_t i = 0; i < 7; ++i)
      f[i] = franka::lowpassFilter(franka::kDeltaT, cmd[i], s.dq_d[i], franka::kDefaultCutoffFrequency);
    lim = franka::limitRate(franka::kMaxJointVelocity, franka::kMaxJointAcceleration, franka::kMaxJointJerk, f,
                            s.dq_d, s.ddq_d);
  }
  double dev = 0, filt = 0;
  for (std::size_t i = 0; i < N; ++i) {
    dev = std::max(dev, std::fabs(lim[i] - f[i]));
    filt = std::max(filt, std::fabs(f[i] - cmd[i]));
  }
  r.worst_fixed_point = std::max(r.worst_fixed_point, dev);
  r.worst_filter_change = std::max(r.worst_filter_change, filt);
  if (dev > kFixedPointTol) ++r.changed;
  if (slot < r.filtered.size()) {
    for (std::size_t i = 0; i < N; ++i) r.filtered[slot][i] = f[i];
    r.have_filtered[slot] = 1;
  }
}

// One scan through libfranka against the MockServer. `path` picks the interface.
void run_scan(CommandPath path, RunRecord& rec) {
  const asee::RobotModel model = asee::panda_model();
  const Eigen::Isometry3d flange_T_probe = asee::asee2::flange_T_probe<double>();
  const Vector7 q0 = asee_franka_test::ready_pose();
  const bool cartesian = path == CommandPath::kCartesianVelocity;

  asee::Pipeline<> pipeline;
  ASSERT_EQ(pipeline.set_rig(asee::asee2::cam1_T_cam2<double>(), asee::asee2::cam1_T_probe<double>(), flange_T_probe),
            asee::Status::kOk);
  {
    auto cs = pipeline.controller.settings();
    cs.robot = model;
    ASSERT_EQ(pipeline.set_controller_settings(cs), asee::Status::kOk);
  }
  MockRobot robot_side(q0, skin_below(q0), pipeline.controller.settings().force.d_threshold);
  static asee::ScanSession session;  // 40 kB of pose history: not on the stack
  asee::SessionSettings ss;
  ss.path = path;
  ASSERT_EQ(session.configure(pipeline.controller.settings(), ss), asee::Status::kOk);
  asee::PerceptionMailbox& mailbox = session.mailbox();
  asee_franka::OperatorRequests requests;

  constexpr std::size_t kMaxTicks = 40000;
  rec.filtered.assign(kMaxTicks, {});
  rec.received.assign(kMaxTicks, {});
  rec.have_filtered.assign(kMaxTicks, 0);
  rec.have_received.assign(kMaxTicks, 0);

  std::atomic<bool> in_loop{false};
  std::atomic<std::uint64_t> first_id{0};
  // The robot side's truth, written by the server thread after each command, read by the client.
  std::atomic<double> true_force{0.0}, misalignment{0.0};
  const auto publish_truth = [&] {
    true_force = robot_side.true_force_z();
    const Eigen::Vector3d z = robot_side.arm().base_T_tip().linear().col(2);
    misalignment = std::acos(std::clamp(z.dot(-robot_side.skin().normal_out), -1.0, 1.0));
  };
  {
    RobotMockServer server;
    {
      franka::Robot robot("127.0.0.1", franka::RealtimeConfig::kIgnore);
      std::uint64_t id = 0;
      serve_prepare(server, robot_side, true, id);
      const asee_franka::StartupReport rep =
          asee_franka::prepare_robot(robot, model, flange_T_probe, asee_franka::StartupSettings{});
      ASSERT_TRUE(rep.ok) << rep.error;
      EXPECT_LT(rep.position_error, 1e-9);
      EXPECT_LT(rep.rotation_error, 1e-9);

      // The motion: Move, move-mode states until the callback runs, then lock step.
      server
          .generic([&](Socket& tcp, Socket& udp) {
            ri::Move::Header header;
            const ri::Move::Request req = server.receiveRequest<ri::Move>(tcp, &header);
            EXPECT_EQ(req.motion_generator_mode, cartesian ? ri::Move::MotionGeneratorMode::kCartesianVelocity
                                                           : ri::Move::MotionGeneratorMode::kJointVelocity);
            EXPECT_EQ(req.controller_mode, ri::Move::ControllerMode::kJointImpedance);
            const std::uint32_t move_id = header.command_id;
            server.sendResponse<ri::Move>(
                tcp, ri::Move::Header(ri::Move::kCommand, move_id, sizeof(ri::Move::Message<ri::Move::Response>)),
                ri::Move::Response(ri::Move::Status::kMotionStarted));
            const ri::MotionGeneratorMode mg =
                cartesian ? ri::MotionGeneratorMode::kCartesianVelocity : ri::MotionGeneratorMode::kJointVelocity;
            std::uint64_t frame = 0;
            auto post_perception = [&](std::uint64_t at) {
              if (at % 33 == 0) mailbox.publish(robot_side.perception(double(at) * 1e-3, ++frame));
            };
            first_id = id + 1;
            while (!in_loop) {
              post_perception(id + 1);
              send_state(udp, robot_side.state(++id, ri::RobotMode::kMove, mg, ri::ControllerMode::kJointImpedance));
              std::this_thread::sleep_for(std::chrono::milliseconds(1));
            }
            for (;;) {
              ri::RobotCommand cmd{};
              udp.receiveBytes(&cmd, sizeof cmd);
              const std::size_t slot = std::size_t(cmd.message_id - first_id);
              if (slot < rec.received.size()) {
                for (int i = 0; i < (cartesian ? 6 : 7); ++i)
                  rec.received[slot][i] = cartesian ? cmd.motion.O_dP_EE_c[i] : cmd.motion.dq_c[i];
                rec.have_received[slot] = 1;
              }
              robot_side.apply(cmd.motion, cartesian);
              publish_truth();
              if (cmd.motion.motion_generation_finished) {
                send_state(udp, robot_side.state(++id, ri::RobotMode::kIdle, ri::MotionGeneratorMode::kIdle,
                                                 ri::ControllerMode::kJointImpedance));
                server.sendResponse<ri::Move>(
                    tcp, ri::Move::Header(ri::Move::kCommand, move_id, sizeof(ri::Move::Message<ri::Move::Response>)),
                    ri::Move::Response(ri::Move::Status::kSuccess));
                break;
              }
              post_perception(id + 1);
              send_state(udp, robot_side.state(++id, ri::RobotMode::kMove, mg, ri::ControllerMode::kJointImpedance));
            }
          })
          .spinOnce();

      asee_franka::ScanLoop loop(session, requests, asee_franka::robot_time);
      bool finish_sent = false, start_sent = false;
      double scanning_since = -1, t0 = -1;
      auto operator_and_record = [&](const franka::RobotState& s) -> std::size_t {
        in_loop = true;
        const double t = s.time.toSec();
        if (t0 < 0) t0 = t;
        if (!start_sent && t - t0 >= 0.2) {  // 0.2 s at home first: no motion may be commanded
          requests.start = true;
          start_sent = true;
        }
        const auto st = static_cast<SessionState>(loop.telemetry().state.load());
        if (st == SessionState::kLanding && rec.t_landing < 0) rec.t_landing = t - t0;
        if (st == SessionState::kScanning && rec.t_scanning < 0) rec.t_scanning = t - t0;
        // Leaving the skin, then the return to the start pose.
        if (st == SessionState::kLeaving && rec.t_returning < 0) rec.t_returning = t - t0;
        if (st == SessionState::kScanning && scanning_since < 0) scanning_since = t;
        if (!finish_sent && scanning_since >= 0 && t - scanning_since >= 2.5) {
          requests.finish = true;  // the operator is done
          finish_sent = true;
          rec.force_at_finish = loop.telemetry().force_z.load();
          rec.true_force_at_finish = true_force.load();
          rec.misalignment_at_finish = misalignment.load();
        }
        if (st == SessionState::kScanning) rec.max_force = std::max(rec.max_force, loop.telemetry().force_z.load());
        rec.max_travel = std::max(rec.max_travel, loop.telemetry().travel.load());
        if (t - t0 > 30.0) requests.stop = true;  // the test's own deadline
        return std::size_t(s.time.toMSec() - first_id.load());
      };
      try {
        if (cartesian) {
          robot.control([&](const franka::RobotState& s, franka::Duration d) {
            const std::size_t slot = operator_and_record(s);
            const franka::CartesianVelocities c = [&] {
              asee_test::CountingThisThread count;
              return loop.cartesian(s, d);
            }();
            check_command<6>(c.O_dP_EE, s, rec, slot);
            if (!start_sent)
              for (double v : c.O_dP_EE) rec.max_idle_command = std::max(rec.max_idle_command, std::fabs(v));
            return c;
          });
        } else {
          robot.control([&](const franka::RobotState& s, franka::Duration d) {
            const std::size_t slot = operator_and_record(s);
            const franka::JointVelocities c = [&] {
              asee_test::CountingThisThread count;
              return loop.joint(s, d);
            }();
            check_command<7>(c.dq, s, rec, slot);
            if (!start_sent)
              for (double v : c.dq) rec.max_idle_command = std::max(rec.max_idle_command, std::fabs(v));
            return c;
          });
        }
      } catch (const franka::Exception& e) {
        ADD_FAILURE() << "franka::Exception: " << e.what();
      }
      rec.end = loop.end();
      rec.t_end = loop.telemetry().ticks.load() * 1e-3;
      rec.perception_results = loop.telemetry().perception_results.load();
      rec.control_steps = loop.telemetry().control_steps.load();
      rec.stale_steps = loop.telemetry().stale_steps.load();
      server.ignoreUdpBuffer();  // finish commands sent after the server's last state
    }  // the robot disconnects
  }    // the server thread ends: everything it recorded is visible
  rec.allocations = asee_test::g_thread_allocations.exchange(0);
}

void expect_scan(const char* name, const RunRecord& r, int n) {
  long compared = 0;
  double worst_wire = 0;
  for (std::size_t k = 0; k < r.filtered.size(); ++k) {
    if (!(r.have_filtered[k] && r.have_received[k])) continue;
    ++compared;
    for (int i = 0; i < n; ++i) worst_wire = std::max(worst_wire, std::fabs(r.filtered[k][i] - r.received[k][i]));
  }
  std::printf("[ mock ] %s: %ld commands, %ld non-finite, worst |limitRate(f) - f| = %.3g (%ld changed); "
              "low-pass changed the stream by up to %.3g; %ld compared on the wire, worst |received - f| = %.3g; "
              "landing at %.3f s, scanning at %.3f s, returning at %.3f s, motion ended at %.3f s (%s); "
              "F_z at finish %.3f N (true %.3f N), max %.3f N; probe axis to skin normal %.2f deg (8.02 at start); "
              "max travel %.4f m; %llu perception results, "
              "%llu control steps (%llu stale); %ld allocations in the callback\n",
              name, r.commands, r.non_finite, r.worst_fixed_point, r.changed, r.worst_filter_change, compared,
              worst_wire, r.t_landing, r.t_scanning, r.t_returning, r.t_end, asee_franka::to_string(r.end),
              r.force_at_finish, r.true_force_at_finish, r.max_force, r.misalignment_at_finish * 57.29577951308232,
              r.max_travel,
              static_cast<unsigned long long>(r.perception_results), static_cast<unsigned long long>(r.control_steps),
              static_cast<unsigned long long>(r.stale_steps), r.allocations);
  EXPECT_GT(r.commands, 3000);
  EXPECT_EQ(r.max_idle_command, 0.0);  // at home, before start: exactly no motion
  EXPECT_EQ(r.non_finite, 0);
  EXPECT_EQ(r.changed, 0);
  EXPECT_LE(r.worst_fixed_point, kFixedPointTol);
  EXPECT_GT(compared, r.commands - 5);
  EXPECT_LE(worst_wire, 1e-12);
  EXPECT_GE(r.t_landing, 0.0);
  EXPECT_GT(r.t_scanning, r.t_landing);
  EXPECT_GT(r.t_returning, r.t_scanning);
  EXPECT_EQ(r.end, asee_franka::LoopEnd::kScanDone);
  EXPECT_NEAR(r.force_at_finish, 3.5, 0.5);
  EXPECT_NEAR(r.force_at_finish, r.true_force_at_finish, 0.05);
  EXPECT_LT(r.max_force, 10.0);
  EXPECT_LT(r.misalignment_at_finish, 0.035);  // normal positioning: within 2 deg of the skin normal
  EXPECT_EQ(r.allocations, 0);
}

TEST(mock, CartesianVelocityScan) {
  RunRecord r;
  run_scan(CommandPath::kCartesianVelocity, r);
  if (HasFatalFailure()) return;
  expect_scan("Cartesian velocity path", r, 6);
}

TEST(mock, JointVelocityScan) {
  RunRecord r;
  run_scan(CommandPath::kJointVelocity, r);
  if (HasFatalFailure()) return;
  expect_scan("joint velocity path", r, 7);
}

// The rig file's load reaches the robot as its payload: mass, centre of mass in the flange frame,
// inertia column-major, as libfranka's setLoad documents them.
TEST(mock, SetsTheRigsLoad) {
  const Vector7 q0 = asee_franka_test::ready_pose();
  MockRobot robot_side(q0, skin_below(q0), 0.179);
  asee::io::RigConfig rig;
  ASSERT_TRUE(asee::io::read_rig_json(
                  "{\"cam1_T_cam2\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], "
                  "\"cam1_T_probe\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], \"load\": {\"mass\": 0.62, "
                  "\"center_of_mass\": [0.001, -0.002, 0.085], \"inertia\": [[1.2e-3, 1e-5, 2e-5], [1e-5, 1.1e-3, 0], "
                  "[2e-5, 0, 4e-4]]}}",
                  rig)
                  .ok);
  LoadRecord got;
  asee_franka::StartupReport rep;
  {
    RobotMockServer server;
    {
      franka::Robot robot("127.0.0.1", franka::RealtimeConfig::kIgnore);
      std::uint64_t id = 0;
      serve_prepare(server, robot_side, true, id, &got);
      rep = asee_franka::prepare_robot(robot, asee::panda_model(), asee::asee2::flange_T_probe<double>(),
                                       asee_franka::StartupSettings{}, rig.load);
    }
  }
  EXPECT_TRUE(rep.ok) << rep.error;
  ASSERT_TRUE(got.received);
  EXPECT_EQ(got.mass, 0.62);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(got.F_x_Cload[static_cast<std::size_t>(i)], rig.load->flange_c_load(i));
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) EXPECT_EQ(got.I_load[static_cast<std::size_t>(3 * c + r)], rig.load->inertia(r, c));
}

// A robot whose EE is not the probe (setEE ignored: the Franka Hand's frame stays): refused.
TEST(mock, RefusesAnEndEffectorThatIsNotTheProbe) {
  const Vector7 q0 = asee_franka_test::ready_pose();
  MockRobot robot_side(q0, skin_below(q0), 0.179);
  asee_franka::StartupReport rep;
  {
    RobotMockServer server;
    {
      franka::Robot robot("127.0.0.1", franka::RealtimeConfig::kIgnore);
      std::uint64_t id = 0;
      serve_prepare(server, robot_side, false, id);
      rep = asee_franka::prepare_robot(robot, asee::panda_model(), asee::asee2::flange_T_probe<double>(),
                                       asee_franka::StartupSettings{});
    }
  }
  std::printf("[ mock ] refused: %s\n", rep.error.c_str());
  EXPECT_FALSE(rep.ok);
  EXPECT_NE(rep.error.find("not asee's probe tip"), std::string::npos) << rep.error;
  EXPECT_GT(rep.position_error, 0.1);
}

}  // namespace
