// SPDX-License-Identifier: MIT
// What one perception frame hands on (PerceptionPipeline::process, the mailbox to the 1 kHz
// tick): the normal estimate, the points left and the time taken after each stage, and eq. (4)'s
// min(d_z). Its own header so that the control side (ScanSession, the mailbox) needs none of the
// stages' code.
#pragma once

#include "asee/perception/normal_estimate.hpp"

#include <cstddef>
#include <limits>

namespace asee {

/// Points left after each stage [points].
struct StageCounts {
  std::size_t cam1_in = 0, cam2_in = 0;            ///< pixels/points offered
  std::size_t cam1_cropped = 0, cam2_cropped = 0;  ///< after the z-crop (b)
  std::size_t cam1_sampled = 0, cam2_sampled = 0;  ///< after the downsample (c)
  std::size_t fused = 0;                           ///< after fusion (d)
  std::size_t after_probe_exclusion = 0;           ///< (e), and the ROI pre-crop when on
  std::size_t after_voxel_grid = 0;                ///< (f)
  std::size_t after_outlier_removal = 0;           ///< (g)
};

/// Wall time of each stage [s].
struct StageTimings {
  double crop = 0, downsample = 0, fusion = 0, probe_exclusion = 0, voxel_grid = 0, outlier_removal = 0,
         normal = 0, total = 0;
};

/// Calls f(name, count) for every field of `c`, in stage order [points]: the one list the tools'
/// JSON and the ROS diagnostics print.
template <class F>
void visit_counts(const StageCounts& c, F&& f) {
  f("cam1_in", c.cam1_in);
  f("cam2_in", c.cam2_in);
  f("cam1_cropped", c.cam1_cropped);
  f("cam2_cropped", c.cam2_cropped);
  f("cam1_sampled", c.cam1_sampled);
  f("cam2_sampled", c.cam2_sampled);
  f("fused", c.fused);
  f("after_probe_exclusion", c.after_probe_exclusion);
  f("after_voxel_grid", c.after_voxel_grid);
  f("after_outlier_removal", c.after_outlier_removal);
}

/// Calls f(name, seconds) for every field of `t`, in stage order [s].
template <class F>
void visit_timings(const StageTimings& t, F&& f) {
  f("crop", t.crop);
  f("downsample", t.downsample);
  f("fusion", t.fusion);
  f("probe_exclusion", t.probe_exclusion);
  f("voxel_grid", t.voxel_grid);
  f("outlier_removal", t.outlier_removal);
  f("normal", t.normal);
  f("total", t.total);
}

struct PerceptionResult {
  NormalEstimate estimate;  ///< the probe normal (h) with its status and diagnostics (i)
  StageCounts counts;
  StageTimings timings;
  /// eq. (4)'s min(d_z): the robust minimum of z in cam1 over the filtered cloud [m] (see
  /// PerceptionPipeline::near_dz_quantile); NaN when the cloud is empty.
  float near_dz = std::numeric_limits<float>::quiet_NaN();
};

}  // namespace asee
