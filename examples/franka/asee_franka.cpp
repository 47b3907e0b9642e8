// SPDX-License-Identifier: MIT
// asee_franka: the reference integration of asee on a Franka arm (Panda with libfranka 0.9.x, or
// FR3 with a newer libfranka). Three threads:
//   perception  replays capture files through asee's PerceptionPipeline (replay_perception.hpp;
//               on a real rig: the integrator's RealSense driver) and posts each result to a
//               lock-free mailbox;
//   control     franka::Robot::control at 1 kHz with ScanLoop (scan_loop.hpp), a thin driver
//               around asee::ScanSession; libfranka's own rate limiter and low-pass left at
//               their defaults; after a reflex, 'recover' runs automaticErrorRecovery;
//   operator    reads start / finish / reset / recover / stop from stdin; Ctrl-C stops.
// Before any motion, prepare_robot() makes the robot's EE and K frames the probe tip and refuses
// to start unless the robot's O_T_EE matches asee's kinematics and the force at rest is small.
// On a franka::Exception the program prints it and exits 1; the robot has stopped by then.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

#include <franka/exception.h>
#include <franka/robot.h>

#include "asee/core/asee2_rig.hpp"
#include "asee/io/rig_json.hpp"
#include "asee/pipeline/pipeline.hpp"
#include "asee_franka/operator_requests.hpp"
#include "asee_franka/options.hpp"
#include "asee_franka/prepare_robot.hpp"
#include "asee_franka/replay_perception.hpp"
#include "asee_franka/scan_loop.hpp"

namespace {

using namespace asee_franka;

// Static storage: the signal handler and the detached console thread may outlive main's locals.
OperatorRequests g_requests;

extern "C" void on_sigint(int) { g_requests.stop.store(true); }

double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double loop_clock(const franka::RobotState&) { return steady_seconds(); }

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "asee_franka: %s\n", what.c_str());
  std::exit(1);
}

void console() {
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line == "start") g_requests.start = true;
    else if (line == "finish") g_requests.finish = true;
    else if (line == "reset") g_requests.reset_fault = true;
    else if (line == "stop") g_requests.stop = true;
    else if (line == "recover") g_requests.recover = true;
    else if (!line.empty())
      std::fprintf(stderr, "asee_franka: unknown command '%s' (start | finish | reset | recover | stop)\n", line.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  std::string error;
  if (!parse_options(argc, argv, opt, error)) fail(error);
  if (opt.help) {
    std::fputs(opt.help_text.c_str(), stdout);
    return 0;
  }
  const asee::RobotModel model = opt.robot;

  // The rig: cameras, probe tip in cam1 and in the flange [m].
  Eigen::Isometry3d cam1_T_cam2 = asee::asee2::cam1_T_cam2<double>();
  Eigen::Isometry3d cam1_T_probe = asee::asee2::cam1_T_probe<double>();
  Eigen::Isometry3d flange_T_probe = asee::asee2::flange_T_probe<double>();
  asee::io::RigConfig rig;
  if (!opt.rig.empty()) {
    const asee::io::ReadResult r = asee::io::read_rig_json_file(opt.rig, rig);
    if (!r.ok) fail(opt.rig + ": " + r.error);
    cam1_T_cam2 = rig.cam1_T_cam2.cast<double>();
    cam1_T_probe = rig.cam1_T_probe.cast<double>();
    if (rig.flange_T_probe) flange_T_probe = rig.flange_T_probe->cast<double>();
  }

  // Perception thread: replayed captures (see the file comment of replay_perception.hpp).
  static asee::ScanSession session;  // configured below; the perception thread publishes into its mailbox
  ReplayPerception replay(session.mailbox(), steady_seconds);
  if (replay.pipeline.set_rig(cam1_T_cam2.cast<float>(), cam1_T_probe.cast<float>()) != asee::Status::kOk)
    fail("the rig's transforms are not rigid motions");
  if (rig.probe_box_min && rig.probe_box_max) {
    replay.pipeline.probe_exclusion.settings.box_min_probe = *rig.probe_box_min;
    replay.pipeline.probe_exclusion.settings.box_max_probe = *rig.probe_box_max;
  }
  if (!replay.load(opt.cam1, opt.cam2, error)) fail(error);

  // Control: the scan session (workflow, laws and 1 kHz supervisor). asee::Pipeline::set_rig
  // gives the controller the rig's flange_T_probe and d~; the session takes them and the arm.
  static asee::Pipeline<> rig_pipeline;
  if (rig_pipeline.set_rig(cam1_T_cam2, cam1_T_probe, flange_T_probe) != asee::Status::kOk)
    fail("the rig's transforms give controller settings asee rejects");
  asee::ProbeControllerSettings<double> cs = opt.controller;  // validated in parse_options
  cs.robot = model;  // the arm's limits bound every command of the laws
  cs.flange_T_probe = rig_pipeline.controller.settings().flange_T_probe;
  cs.force.d_threshold = rig_pipeline.controller.settings().force.d_threshold;
  if (const std::string why = asee::validate_session(opt.session, cs); !why.empty()) fail(why);
  if (session.configure(cs, opt.session) != asee::Status::kOk) fail("session settings rejected");
  StartupSettings ss;
  ss.max_rest_force = opt.max_rest_force;
  ss.collision_force = 2.0 * cs.safety.force_cap;

  std::printf("asee_franka: %s, %s path, %zu replayed frame(s) at %.0f Hz\n", model.name,
              opt.path == asee::CommandPath::kJointVelocity ? "joint velocity" : "Cartesian velocity", opt.cam1.size(),
              opt.replay_rate);
  std::printf("asee_franka: WARNING: the camera frames are replayed from files; the robot acts on recordings, "
              "not on the scene in front of the probe\n");
  try {
    franka::Robot robot(opt.ip);
    if (!rig.load)
      std::printf("asee_franka: the rig file gives no 'load': the mount's mass must be set in Desk\n");
    const StartupReport rep = prepare_robot(robot, model, flange_T_probe, ss, rig.load);
    if (!rep.ok) fail(rep.error);
    std::printf("asee_franka: end effector = probe tip (O_T_EE vs asee: %.2e m, %.2e rad); F_z at rest %.2f N\n",
                rep.position_error, rep.rotation_error, rep.rest_force_z);

    replay.start(opt.replay_rate);
    std::signal(SIGINT, on_sigint);
    std::thread(console).detach();
    std::printf("asee_franka: type 'start' to land and scan, 'finish' to return home, 'stop' to stop\n");

    // One motion per pass; after a reflex (franka::ControlException: the robot stopped itself)
    // the operator decides: 'recover' runs automaticErrorRecovery and a new motion from home (the
    // session starts again from where the arm is), 'stop' ends the program. A lost connection
    // (franka::NetworkException) is never retried here: it ends the program.
    for (bool more = true; more;) {
      ScanLoop loop(session, g_requests, loop_clock);
      std::atomic<bool> running{true};
      std::thread status([&] {
        while (running) {
          std::this_thread::sleep_for(std::chrono::seconds(1));
          const LoopTelemetry& t = loop.telemetry();
          std::printf("asee_franka: %s (fault: %s), F_z %.2f N, travel %.3f m, %llu frames, %llu control steps\n",
                      asee::to_string(static_cast<asee::SessionState>(t.state.load())),
                      asee::to_string(static_cast<asee::FaultCause>(t.fault.load())), t.force_z.load(),
                      t.travel.load(), static_cast<unsigned long long>(t.perception_results.load()),
                      static_cast<unsigned long long>(t.control_steps.load()));
        }
      });
      const auto stop_status = [&] {
        running = false;
        status.join();
      };
      // libfranka 0.9.x's defaults: ControllerMode::kJointImpedance, limit_rate = true,
      // cutoff_frequency = kDefaultCutoffFrequency (100 Hz). From 0.10 limit_rate defaults to
      // false: the session's shaper keeps every command inside the arm's limits, so libfranka's
      // limiter changes nothing either way (docs/franka.md).
      try {
        if (opt.path == asee::CommandPath::kJointVelocity)
          robot.control([&](const franka::RobotState& s, franka::Duration d) { return loop.joint(s, d); });
        else
          robot.control([&](const franka::RobotState& s, franka::Duration d) { return loop.cartesian(s, d); });
        stop_status();
        std::printf("asee_franka: motion ended: %s (%s)\n", to_string(loop.end()),
                    asee::to_string(static_cast<asee::FaultCause>(loop.telemetry().fault.load())));
        more = false;
      } catch (const franka::ControlException& e) {
        stop_status();
        std::fprintf(stderr, "asee_franka: the robot stopped the motion (franka::ControlException: %s); "
                     "type 'recover' to run its error recovery, 'stop' to quit\n", e.what());
        g_requests.recover = false;
        while (!g_requests.recover.load() && !g_requests.stop.load())
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        if (g_requests.stop.load()) {
          replay.stop();
          return 1;
        }
        robot.automaticErrorRecovery();
        session.reset();  // home, the stream at rest; 'start' begins a new scan from here
        std::printf("asee_franka: recovered; type 'start' to scan again\n");
      } catch (...) {
        stop_status();
        throw;
      }
    }
    replay.stop();
  } catch (const franka::NetworkException& e) {
    replay.stop();
    std::fprintf(stderr, "asee_franka: franka::Exception: the connection to the robot failed: %s\n", e.what());
    return 1;
  } catch (const franka::Exception& e) {
    replay.stop();
    std::fprintf(stderr, "asee_franka: franka::Exception: %s\n", e.what());
    return 1;
  }
  return 0;
}
