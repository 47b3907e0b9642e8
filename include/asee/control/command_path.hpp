// SPDX-License-Identifier: MIT
// Which Franka interface carries the command: the controller bounds the twist for it, the 1 kHz
// shaper streams it.
#pragma once

#include <cstdint>
#include <string_view>

namespace asee {

/// Which interface the stream feeds.
enum class CommandPath : std::uint8_t {
  kCartesianVelocity = 0,  ///< franka::CartesianVelocities (O_dP_EE, end effector = probe tip)
  kJointVelocity,          ///< franka::JointVelocities (the guard may use the null space)
};

constexpr const char* to_string(CommandPath p) {
  return p == CommandPath::kJointVelocity ? "joint_velocity" : "cartesian_velocity";
}

/// "cartesian" or "joint" (as the tools and the ROS parameters spell it) to a CommandPath; false
/// (p unchanged) for anything else.
inline bool parse_command_path(const char* s, CommandPath& p) {
  if (s == nullptr) return false;
  const std::string_view v(s);
  if (v == "cartesian") {
    p = CommandPath::kCartesianVelocity;
  } else if (v == "joint") {
    p = CommandPath::kJointVelocity;
  } else {
    return false;
  }
  return true;
}

}  // namespace asee
