// SPDX-License-Identifier: MIT
// Command line of asee_franka. parse_options() never exits: it returns a one-line error.
#pragma once

#include <string>
#include <vector>

#include "asee/control/controller_settings.hpp"
#include "asee/control/joint_space_shaper.hpp"
#include "asee/core/asee2_rig.hpp"
#include "asee/session/session_settings.hpp"
#include "asee/robot/robot_model.hpp"
#include "tool_cli.hpp"

namespace asee_franka {

constexpr const char* kSynopsis =
    "usage: asee_franka --ip ADDRESS --cam1 FILE [--cam1 FILE ...] [--cam2 FILE ...] [options]\n"
    "The asee workflow on a real Franka arm, with camera frames replayed from captures.";

constexpr const char* kFooter =
    "THE CAMERA FRAMES ARE REPLAYED FROM FILES: this example does not see the patient. The normal and\n"
    "the distance it acts on come from the recordings, not from the scene in front of the probe. Put\n"
    "your RealSense driver in place of the replay (asee_franka/replay_perception.hpp) before any\n"
    "contact with a person.\n"
    "Operator commands on stdin, one per line: start | finish | reset | recover | stop (Ctrl-C: stop).\n"
    "Exit: 0 motion ended normally, 1 bad arguments, a refused start or a franka::Exception.";

struct Options {
  bool help = false;
  std::string help_text;  ///< CLI11's help, filled with --help
  std::string ip;
  asee::RobotModel robot = asee::panda_model();
  asee::CommandPath path = asee::CommandPath::kCartesianVelocity;
  std::vector<std::string> cam1, cam2;
  std::string rig;
  double replay_rate = 30.0;    ///< [Hz]
  double max_rest_force = 1.0;  ///< [N]
  /// The library's settings, from their one description (controller_settings.hpp,
  /// session_settings.hpp); the rig's flange_T_probe and d~, the arm's limits and the session's
  /// path (--path) are set apart.
  asee::ProbeControllerSettings<double> controller{};
  asee::SessionSettings session{};
};

/// Fills `o` from argv (CLI11, with the tools' validators: examples/tool_cli.hpp); false with a
/// one-line `error` on the first bad argument. An unknown option is named before anything it may
/// have caused (a typo in --cam1 would otherwise read as "--cam1 FILE is required").
inline bool parse_options(int argc, const char* const* argv, Options& o, std::string& error) {
  namespace cli = asee::tool;
  o = Options{};
  CLI::App app{kSynopsis, "asee_franka"};
  cli::configure(app);
  app.footer(kFooter);
  app.add_option("--ip", o.ip, "the robot's FCI address (Desk: FCI activated, brakes open)")->type_name("ADDRESS");
  app.add_option_function<std::string>("--robot", [&o](const std::string& v) { cli::parse_franka_model(v.c_str(), o.robot); },
                                       "arm model for the limits (panda: libfranka 0.9.x, FER; fr3: FR3)")
      ->check(cli::one_of(&cli::parse_franka_model, "'panda' or 'fr3'"))
      ->default_str(o.robot.name)
      ->type_name("panda|fr3");
  app.add_option_function<std::string>("--path", [&o](const std::string& v) { asee::parse_command_path(v.c_str(), o.path); },
                                       "command interface: franka::CartesianVelocities (O_dP_EE, EE = probe tip) or "
                                       "franka::JointVelocities")
      ->check(cli::one_of(&asee::parse_command_path, "'cartesian' or 'joint'"))
      ->default_str("cartesian")
      ->type_name("cartesian|joint");
  app.add_option("--cam1", o.cam1, "a camera-1 capture (.pcd, .ply, .npy) [m]; repeat for a sequence")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->type_name("FILE");
  app.add_option("--cam2", o.cam2, "the matching camera-2 capture; as many as --cam1, or none")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->type_name("FILE");
  app.add_option("--rig", o.rig, "rig JSON (cam1_T_cam2, cam1_T_probe, optional flange_T_probe); default: the A-SEE 2.0 rig")
      ->type_name("FILE");
  app.add_option("--replay-rate", o.replay_rate, "frames per second the captures are replayed at [Hz]")
      ->check(cli::number_in(1.0, 90.0))
      ->capture_default_str();
  app.add_option("--max-rest-force", o.max_rest_force, "refuse to start if |F_z| at rest exceeds this (load not set in Desk) [N]")
      ->check(cli::number_in(0.0, 5.0))
      ->capture_default_str();
  cli::add_settings(app, [&o](auto&& f) { asee::visit_controller_settings(o.controller, f); }, "Control options");
  cli::add_settings(app, [&o](auto&& f) { asee::visit_session_settings(o.session, f); }, "Session options");
  auto unknown = [&app]() -> std::string {
    const std::string u = cli::unparsed(app);
    return u.empty() ? u : u + " (see --help)";
  };
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    o.help = true;
    o.help_text = app.help();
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
  // The settings' ranges and rules, against the chosen arm's limits.
  o.controller.robot = o.robot;
  // d~ is the rig's (Pipeline::set_rig); the default rig's stands in until the rig file is read.
  o.controller.force.d_threshold = asee::asee2::cam1_T_probe<double>().translation().z();
  o.session.path = o.path;
  error = asee::validate_session(o.session, o.controller);
  if (!error.empty()) error += " (see --help)";
  return error.empty();
}

}  // namespace asee_franka
