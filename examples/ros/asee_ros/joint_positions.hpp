// SPDX-License-Identifier: MIT
// The 7 joint positions of a sensor_msgs/JointState: by name when the message names its joints,
// else its first 7 positions in order.
#pragma once

#include <sensor_msgs/JointState.h>

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <string>

namespace asee_ros {

/// The positions of `names` in m, into q [rad]. False (q untouched) when a name is missing or
/// the message is too short; `found` says how many of the 7 were there.
inline bool joint_positions(const sensor_msgs::JointState& m, const std::array<std::string, 7>& names,
                            Eigen::Matrix<double, 7, 1>& q, int& found) {
  Eigen::Matrix<double, 7, 1> r;
  found = 0;
  if (m.name.empty()) {
    if (m.position.size() < 7) return false;
    for (int j = 0; j < 7; ++j) r(j) = m.position[static_cast<std::size_t>(j)];
    found = 7;
  } else {
    for (std::size_t j = 0; j < 7; ++j) {
      for (std::size_t k = 0; k < m.name.size() && k < m.position.size(); ++k) {
        if (m.name[k] == names[j]) {
          r(static_cast<int>(j)) = m.position[k];
          ++found;
          break;
        }
      }
    }
    if (found != 7) return false;
  }
  q = r;
  return true;
}

}  // namespace asee_ros
