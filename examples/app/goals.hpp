// SPDX-License-Identifier: MIT
// The reference app's goals, in one place for the app. The app judges its results against them,
// prints the verdicts in its table and writes them to summary.json ("goals": value, limit, met).
// The app-goals ctest (tests/app/run_reference_app.cmake) types its own copy of each name and
// limit, and fails when summary.json lacks a goal, holds another limit, or a figure is off it:
// a change here is a change there.
#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace asee::app {

/// Each goal's limit; every verdict is value <= limit (|value| for the force mean).
struct GoalLimits {
  double a1_residual_deg = 0.5;   ///< A1 residual, mean over phases [deg]
  double a1_response_s = 1.0;     ///< A1 response time, mean [s]
  double a2_error_deg = 2.0;      ///< A2 normal error over the 12 targets, mean [deg]
  double a3_chamfer_mm = 1.0;     ///< A3 Chamfer distance [mm]
  double force_mean_n = 0.05;     ///< |true force error mean| while scanning [N]
  double force_std_n = 0.15;      ///< true force error std [N]
  double forearm_tip_deg = 3.0;   ///< tip estimator on the forearm 0-1.5 cm off the ridge, mean [deg]
  /// The tip estimator with the skin dimpled 2-5 mm (the indentation sweep), mean and max [deg].
  double forearm_indented_mean_deg = 1.5, forearm_indented_max_deg = 3.0;
  double torso_indented_mean_deg = 1.2, torso_indented_max_deg = 2.5;
};

inline constexpr GoalLimits kGoals{};

struct Verdict {
  std::string key;  ///< summary.json's name, with its unit
  double value = NAN, limit = NAN;
  bool met = false;  ///< false too when the value could not be measured (NaN)
};

/// The verdicts of one run, in the order they were judged.
class Verdicts {
 public:
  /// value <= limit; a NaN value is not met.
  bool at_most(const std::string& key, double value, double limit) {
    const bool met = std::isfinite(value) && value <= limit;
    all_.push_back({key, value, limit, met});
    return met;
  }
  const std::vector<Verdict>& all() const { return all_; }
  bool all_met() const {
    for (const Verdict& v : all_)
      if (!v.met) return false;
    return !all_.empty();
  }

 private:
  std::vector<Verdict> all_;
};

}  // namespace asee::app
