// SPDX-License-Identifier: MIT
// The indentation experiment (beyond the paper): the normal error of both estimators against the
// depth the probe presses the skin in, 0-6 mm in 0.5 mm steps, the dimple fading over the rig's
// radius (15 mm by default). Forearm 0-1.5 cm off the ridge and the 12 torso targets, each a
// probe held still (sim/pressed_frame.hpp); the same seeded frames (noise, calibration error's
// direction) at every depth, so the curve shows the depth, not the draw. The world's noise and
// calibration error are used; the dimple is the swept variable, so it is there even in --ideal.
#pragma once

#include "app/closed_loop.hpp"
#include "app/experiment_static.hpp"
#include "app/progress.hpp"
#include "sim/pressed_frame.hpp"

#include <algorithm>
#include <fstream>
#include <thread>

namespace asee::app {

/// One point of the figure: an estimator on an anatomy at a depth.
struct IndentationPoint {
  double depth_mm = 0.0;
  const char* anatomy = "";    ///< "forearm" or "torso"
  const char* estimator = "";  ///< "tip" or "paper"
  double mean_deg = -1.0, max_deg = -1.0;  ///< over the valid frames (-1: none)
  int n = 0, invalid = 0;                  ///< frames with a normal, without one
};

struct IndentationResult {
  std::vector<IndentationPoint> points;
  /// The point at depth [mm] (nullptr when not swept).
  const IndentationPoint* at(const char* anatomy, const char* estimator, double depth_mm) const {
    for (const IndentationPoint& p : points)
      if (std::string(p.anatomy) == anatomy && std::string(p.estimator) == estimator &&
          std::fabs(p.depth_mm - depth_mm) < 1e-9)
        return &p;
    return nullptr;
  }
};

/// The tip estimator's error over the swept depths in [lo_mm, hi_mm] on one anatomy: the mean
/// over all frames and the largest; NaN for both when a frame gave no normal.
struct DepthRange {
  double mean_deg = NAN, max_deg = NAN;
};
inline DepthRange tip_error_over(const IndentationResult& r, const char* anatomy, double lo_mm, double hi_mm) {
  double sum = 0.0, mx = 0.0;
  int n = 0;
  for (const IndentationPoint& p : r.points) {
    if (std::string(p.anatomy) != anatomy || std::string(p.estimator) != "tip") continue;
    if (p.depth_mm < lo_mm - 1e-9 || p.depth_mm > hi_mm + 1e-9) continue;
    if (p.invalid > 0 || p.n == 0) return {};
    sum += p.mean_deg * p.n;
    n += p.n;
    mx = std::max(mx, p.max_deg);
  }
  if (n == 0) return {};
  return {sum / n, mx};
}

inline IndentationPoint indentation_point(double depth_mm, const char* anatomy, const char* estimator,
                                          const std::vector<double>& deg, int invalid) {
  IndentationPoint p;
  p.depth_mm = depth_mm;
  p.anatomy = anatomy;
  p.estimator = estimator;
  p.n = static_cast<int>(deg.size());
  p.invalid = invalid;
  if (!deg.empty()) {
    p.mean_deg = mean_std(deg).mean;
    p.max_deg = *std::max_element(deg.begin(), deg.end());
  }
  return p;
}

/// Both estimators' errors on the forearm and the torso frames at one depth.
struct DepthErrors {
  EstimatorErrors forearm, torso;
};

/// Scores the frames of one depth: frame k of an anatomy is seeded seed0 + base + k at every
/// depth; the pipeline is told each frame's calibrated rig.
inline DepthErrors score_depth(const sim::PressRig& rig, Pipeline<>& pipe, const sim::Press& press,
                               std::uint64_t seed0, sim::PressedFrame& f) {
  auto score = [&](auto build, std::uint64_t seed, EstimatorErrors& e) {
    sim::render_pressed(build, press, rig, seed, f);
    pipe.set_rig(f.calibrated.cam1_T_cam2, f.calibrated.cam1_T_probe, f.calibrated.flange_T_probe);
    estimate_both(pipe, f.cam1, f.cam2, f.truth_probe, e);
  };
  DepthErrors d;
  std::uint64_t seed = seed0 + 200;
  for (double off : sim::kForearmOffsets)
    score([&](sim::Scene& sc, const Eigen::Isometry3d& T) { return sim::add_forearm(sc, T, off); }, ++seed, d.forearm);
  seed = seed0 + 300;
  for (double el : sim::kTorsoElevations)
    for (double az : sim::kTorsoAzimuths)
      score([&](sim::Scene& sc, const Eigen::Isometry3d& T) {
        return sim::add_torso(sc, T, az, el, sim::kTorsoProbeTilt);
      }, ++seed, d.torso);
  return d;
}

inline IndentationResult run_indentation(const sim::RigSettings& rs, const PipelineSetup& setup,
                                         const Progress& progress, const std::string& csv_path) {
  constexpr int kSteps = 13;      // 0, 0.5, ..., 6 mm
  constexpr double kStep = 5e-4;  // [m]
  sim::PressRig rig;
  rig.camera.intrinsics = sim::d405_intrinsics(rs.width, rs.height);
  rig.camera.noise = rs.noise;
  rig.cam1_T_cam2 = rs.cam1_T_cam2;
  rig.cam1_T_probe = rs.cam1_T_probe;
  rig.flange_T_probe = rs.flange_T_probe;
  rig.calibration = rs.calibration;
  auto press_at = [&](int step) {
    sim::Press p;
    p.depth = kStep * step;
    p.radius = rs.indentation_radius;
    return p;
  };
  // Two workers, each its own camera (render caches) and pipeline; every frame seeded, so the
  // result does not depend on the threads.
  std::vector<DepthErrors> at(kSteps);
  auto worker = [&](int first) {
    sim::PressRig own = rig;
    Pipeline<> pipe;
    setup(pipe);
    sim::PressedFrame f;
    for (int step = first; step < kSteps; step += 2) at[step] = score_depth(own, pipe, press_at(step), rs.seed * 1000, f);
  };
  std::thread other(worker, 1);
  worker(0);
  other.join();
  IndentationResult r;
  std::ofstream csv(csv_path);
  csv << "depth_mm,radius_mm,anatomy,estimator,mean_deg,max_deg,n,invalid\n";
  for (int step = 0; step < kSteps; ++step) {
    const sim::Press press = press_at(step);
    const double mm = press.depth * 1e3;
    const EstimatorErrors &arm = at[step].forearm, &torso = at[step].torso;
    for (const IndentationPoint& p : {indentation_point(mm, "forearm", "tip", arm.tip, arm.tip_invalid),
                                      indentation_point(mm, "forearm", "paper", arm.paper, arm.paper_invalid),
                                      indentation_point(mm, "torso", "tip", torso.tip, torso.tip_invalid),
                                      indentation_point(mm, "torso", "paper", torso.paper, torso.paper_invalid)}) {
      csv << p.depth_mm << ',' << press.radius * 1e3 << ',' << p.anatomy << ',' << p.estimator << ',' << p.mean_deg
          << ',' << p.max_deg << ',' << p.n << ',' << p.invalid << '\n';
      r.points.push_back(p);
    }
    const std::size_t k = r.points.size();
    progress.line("IND", fmt(mm, 1) + " mm: forearm tip " + fmt(r.points[k - 4].mean_deg, 2) + " / paper " +
                             fmt(r.points[k - 3].mean_deg, 2) + " deg, torso tip " + fmt(r.points[k - 2].mean_deg, 2) +
                             " / paper " + fmt(r.points[k - 1].mean_deg, 2) + " deg (mean)");
  }
  return r;
}

}  // namespace asee::app
