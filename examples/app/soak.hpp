// SPDX-License-Identifier: MIT
// Soak test: a teleoperated forearm scan for a long stretch of simulated time at
// 1 kHz, faster than real time, with seeded random fault episodes (every FaultKind) separated
// by clear spells, every frame and every 1 ms command checked by the SafetyMonitor.
// Speed: the statistical outlier removal dominates the frame cost, so the soak runs a lighter
// perception profile (8 mm voxels, SOR k = 10) on 64x36 depth images by default; one simulated
// hour takes about 4 min of CPU here. Example-side code, not part of the library.
#pragma once

#include "app/progress.hpp"
#include "app/scan_session.hpp"

#include <chrono>
#include <random>

namespace asee::app {

struct SoakSettings {
  double duration_s = 120.0;  ///< simulated time [s]
  int width = 64, height = 36;  ///< depth image size [px]
  float voxel_leaf = 0.008f;  ///< [m]
  std::size_t sor_k = 10;     ///< [points]
  double clear_min_s = 4.0, clear_max_s = 8.0;        ///< clear spell after each fault [s]
  double fault_min_s = 0.3, fault_max_s = 1.5;        ///< fault episode duration [s]
  std::uint64_t seed = 1;
};

struct SoakResult {
  SafetyCounts counts;
  int faults = 0;          ///< fault episodes injected (started before the end)
  int per_kind[static_cast<int>(FaultKind::kCount)] = {};
  double sim_s = 0.0, wall_s = 0.0;  ///< [s]
  double force_cap = 10.0;           ///< [N]
  bool goals_met() const {
    return counts.limit_violations() == 0 && counts.nan_outputs == 0 && counts.force_cap_violations == 0 &&
           counts.orientation_violations == 0 && counts.max_true_force <= force_cap && counts.commands > 0;
  }
};

inline SoakResult run_soak(const SoakSettings& so, const Progress& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  ScanSessionSettings ss;
  ss.rig.width = so.width;
  ss.rig.height = so.height;
  ss.rig.seed = so.seed;
  ss.voxel_leaf = so.voxel_leaf;
  ss.sor_k = so.sor_k;
  ss.fault_seed = so.seed * 7919 + 1;
  ScanSession s(ss);
  s.keep_frames = false;
  // Faults start once the probe is on the arm; the schedule is drawn up front from the seed.
  const double tc = s.run_to_contact();
  std::mt19937_64 rng(so.seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::uniform_int_distribution<int> kind(0, static_cast<int>(FaultKind::kCount) - 1);
  SoakResult r;
  double t = (tc > 0.0 ? tc : s.rig.time()) + 2.0;
  while (t < so.duration_s) {
    FaultEpisode e;
    e.kind = static_cast<FaultKind>(kind(rng));
    e.start = t;
    e.duration = so.fault_min_s + (so.fault_max_s - so.fault_min_s) * uni(rng);
    s.faults.add(e);
    t = s.faults.clear_time(e) + so.clear_min_s + (so.clear_max_s - so.clear_min_s) * uni(rng);
  }
  progress.line("SOAK", std::to_string(s.faults.episodes().size()) + " fault episodes scheduled over " +
                            fmt(so.duration_s, 0) + " s (" + std::to_string(so.width) + "x" +
                            std::to_string(so.height) + ", seed " + std::to_string(so.seed) + ")");
  double next_report = 300.0;
  while (s.rig.time() + 1e-9 < so.duration_s) {
    s.run_until(std::min(so.duration_s, s.rig.time() + 10.0));
    if (s.rig.time() >= next_report) {
      progress.line("SOAK", "t = " + fmt(s.rig.time(), 0) + " s: " + s.counts().summary());
      next_report += 300.0;
    }
  }
  r.counts = s.counts();
  for (const FaultEpisode& e : s.faults.episodes()) {
    if (e.start >= s.rig.time()) continue;
    ++r.faults;
    ++r.per_kind[static_cast<int>(e.kind)];
  }
  r.sim_s = s.rig.time();
  r.force_cap = s.pipe.controller.settings().safety.force_cap;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace asee::app
