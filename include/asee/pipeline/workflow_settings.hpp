// SPDX-License-Identifier: MIT
// The workflow's settings, each described once (core/setting.hpp), as the perception's and the
// controller's are: the ROS control node's parameters, docs/settings.md and validate_workflow()
// are made from visit_workflow_settings.
#pragma once

#include "asee/core/setting.hpp"
#include "asee/pipeline/workflow.hpp"
#include "asee/robot/robot_model.hpp"

#include <string>

namespace asee {

/// Calls f(const SettingInfo&, field&) for every setting of `s` (const to read only).
template <class S, class F>
void visit_workflow_settings(S& s, F&& f) {
  f(SettingInfo{"q_home", "q-home", "rad", "home configuration, 7 joints (Franka's \"ready\" pose)",
                Range::closed(-3.8, 4.6)},
    s.q_home);
  f(SettingInfo{"workflow/return_gain", "return-gain", "1/s", "joint-space gain while returning home",
                Range::above(0, 10)},
    s.return_gain);
  f(SettingInfo{"workflow/return_max_qdot", "return-max-qdot", "rad/s", "joint speed cap while returning home",
                Range::above(0, 2)},
    s.return_max_qdot);
  f(SettingInfo{"workflow/home_tolerance", "home-tolerance", "rad", "|q - q_home|_inf that counts as home",
                Range::above(0, 0.5)},
    s.home_tolerance);
  f(SettingInfo{"workflow/fault_force_lost", "fault-force-lost", "s", "force reading missing this long in contact: fault",
                Range::above(0, 60)},
    s.fault_force_lost);
}

/// Every setting inside its range; "" when all are, else one line naming the first that is not.
inline std::string validate_workflow(const WorkflowSettings& s) {
  return first_out_of_range([&s](auto&& f) { visit_workflow_settings(s, f); });
}

/// The same, and q_home inside the arm's soft limits (each joint limit less `limit_margin`
/// [rad], the joint guard's): a home beyond them would be a return that drives into a limit.
inline std::string validate_workflow(const WorkflowSettings& s, const RobotModel& robot, double limit_margin) {
  if (std::string why = validate_workflow(s); !why.empty()) return why;
  for (int i = 0; i < 7; ++i) {
    const auto j = static_cast<std::size_t>(i);
    if (!(s.q_home(i) >= robot.q_min[j] + limit_margin && s.q_home(i) <= robot.q_max[j] - limit_margin))
      return "q_home: joint " + std::to_string(i + 1) + " lies outside the " + robot.name + "'s soft limits";
  }
  return {};
}

}  // namespace asee
