// SPDX-License-Identifier: MIT
// Command line of asee_franka. parse_options() never exits: it returns a one-line error.
#pragma once

#include <cstdlib>
#include <string>
#include <vector>

#include "asee/control/joint_space_shaper.hpp"
#include "asee/robot/robot_model.hpp"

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

namespace detail {
inline bool parse_number(const std::string& flag, const char* s, double lo, double hi, double& v, std::string& error) {
  char* end = nullptr;
  v = std::strtod(s, &end);
  if (end == s || *end != '\0' || !(v >= lo && v <= hi)) {
    error = flag + " expects a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + s + "'";
    return false;
  }
  return true;
}
}  // namespace detail

/// Fills `o` from argv; false with a one-line `error` on the first bad argument.
inline bool parse_options(int argc, const char* const* argv, Options& o, std::string& error) {
  o = Options{};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      o.help = true;
      return true;
    }
    if (a.rfind("--", 0) != 0) {
      error = "unexpected argument '" + a + "' (see --help)";
      return false;
    }
    if (i + 1 >= argc) {
      error = "missing value after '" + a + "' (see --help)";
      return false;
    }
    const char* v = argv[++i];
    if (a == "--ip") {
      o.ip = v;
    } else if (a == "--robot") {
      if (!asee::parse_robot_kind(v, o.robot)) {
        error = "--robot must be 'panda' or 'fr3', got '" + std::string(v) + "'";
        return false;
      }
    } else if (a == "--path") {
      const std::string p = v;
      if (p == "cartesian") o.path = asee::CommandPath::kCartesianVelocity;
      else if (p == "joint") o.path = asee::CommandPath::kJointVelocity;
      else {
        error = "--path must be 'cartesian' or 'joint', got '" + p + "'";
        return false;
      }
    } else if (a == "--cam1") {
      o.cam1.push_back(v);
    } else if (a == "--cam2") {
      o.cam2.push_back(v);
    } else if (a == "--rig") {
      o.rig = v;
    } else if (a == "--replay-rate") {
      if (!detail::parse_number(a, v, 1.0, 90.0, o.replay_rate, error)) return false;
    } else if (a == "--max-travel") {
      if (!detail::parse_number(a, v, 0.005, 0.5, o.max_travel, error)) return false;
    } else if (a == "--max-rest-force") {
      if (!detail::parse_number(a, v, 0.0, 5.0, o.max_rest_force, error)) return false;
    } else {
      error = "unknown flag '" + a + "' (see --help)";
      return false;
    }
  }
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
