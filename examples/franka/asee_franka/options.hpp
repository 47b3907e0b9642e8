// SPDX-License-Identifier: MIT
// Command line of asee_franka. parse_options() never exits: it returns a one-line error.
#pragma once

#include <string>
#include <vector>

#include "asee/control/joint_space_shaper.hpp"
#include "asee/robot/robot_model.hpp"
#include "tool_cli.hpp"

namespace asee_franka {

constexpr const char* kUsage =
    "usage: asee_franka --ip ADDRESS --cam1 FILE [--cam1 FILE ...] [--cam2 FILE ...] [options]\n"
    "  --ip ADDRESS          the robot's FCI address (Desk: FCI activated, brakes open)\n"
    "  --robot panda|fr3     arm model for the limits (panda: libfranka 0.9.x, FER; fr3: FR3) (panda)\n"
    "  --path cartesian|joint  command interface: franka::CartesianVelocities (O_dP_EE, EE = probe tip)\n"
    "                        or franka::JointVelocities (cartesian)\n"
    "  --cam1 FILE           a camera-1 capture (.pcd, .ply, .npy) [m]; repeat for a sequence\n"
    "  --cam2 FILE           the matching camera-2 capture; as many as --cam1, or none\n"
    "  --rig FILE            rig JSON (cam1_T_cam2, cam1_T_probe, optional flange_T_probe) (A-SEE 2.0 rig)\n"
    "  --replay-rate HZ      frames per second the captures are replayed at [Hz] (30)\n"
    "  --max-travel M        the motion stops when the probe tip is this far from where it started [m] (0.15)\n"
    "  --max-rest-force N    refuse to start if |F_z| at rest exceeds this (load not set in Desk) [N] (1.0)\n"
    "  --help                this text\n"
    "THE CAMERA FRAMES ARE REPLAYED FROM FILES: this example does not see the patient. The normal and\n"
    "the distance it acts on come from the recordings, not from the scene in front of the probe. Put\n"
    "your RealSense driver in place of the replay (asee_franka/replay_perception.hpp) before any\n"
    "contact with a person.\n"
    "operator commands on stdin, one per line: start | finish | reset | stop (Ctrl-C: stop)\n"
    "exit: 0 motion ended normally, 1 bad arguments, a refused start or a franka::Exception\n";

struct Options {
  bool help = false;
  std::string ip;
  asee::RobotKind robot = asee::RobotKind::kPanda;
  asee::CommandPath path = asee::CommandPath::kCartesianVelocity;
  std::vector<std::string> cam1, cam2;
  std::string rig;
  double replay_rate = 30.0;    ///< [Hz]
  double max_travel = 0.15;     ///< [m]
  double max_rest_force = 1.0;  ///< [N]
};

/// Fills `o` from argv (CLI11, with the tools' validators: examples/tool_cli.hpp); false with a
/// one-line `error` on the first bad argument. An unknown option is named before anything it may
/// have caused (a typo in --cam1 would otherwise read as "--cam1 FILE is required").
inline bool parse_options(int argc, const char* const* argv, Options& o, std::string& error) {
  namespace cli = asee::tool;
  o = Options{};
  CLI::App app{"asee_franka", "asee_franka"};
  cli::configure(app);
  app.add_option("--ip", o.ip);
  app.add_option_function<std::string>("--robot", [&o](const std::string& v) { asee::parse_robot_kind(v.c_str(), o.robot); })
      ->check(cli::one_of(&asee::parse_robot_kind, "'panda' or 'fr3'"));
  app.add_option_function<std::string>("--path", [&o](const std::string& v) { asee::parse_command_path(v.c_str(), o.path); })
      ->check(cli::one_of(&asee::parse_command_path, "'cartesian' or 'joint'"));
  app.add_option("--cam1", o.cam1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--cam2", o.cam2)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--rig", o.rig);
  app.add_option("--replay-rate", o.replay_rate)->check(cli::number_in(1.0, 90.0));
  app.add_option("--max-travel", o.max_travel)->check(cli::number_in(0.005, 0.5));
  app.add_option("--max-rest-force", o.max_rest_force)->check(cli::number_in(0.0, 5.0));
  auto unknown = [&app]() -> std::string {
    const std::string u = cli::unparsed(app);
    return u.empty() ? u : u + " (see --help)";
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    o.help = true;
    return true;
  } catch (const CLI::ParseError& e) {
    error = unknown();
    if (error.empty()) error = std::string(e.what()) + " (see --help)";
    for (char& c : error)
      if (c == '\n' || c == '\r') c = ' ';
    return false;
  }
  error = unknown();
  if (!error.empty()) return false;
  if (o.ip.empty()) {
    error = "--ip ADDRESS is required (see --help)";
    return false;
  }
  if (o.cam1.empty()) {
    error = "--cam1 FILE is required: the perception thread replays captures (see --help)";
    return false;
  }
  if (!o.cam2.empty() && o.cam2.size() != o.cam1.size()) {
    error = "--cam2 given " + std::to_string(o.cam2.size()) + " times, --cam1 " + std::to_string(o.cam1.size()) +
            " times: give one cam2 file per cam1 file, or none";
    return false;
  }
  return true;
}

}  // namespace asee_franka
