// SPDX-License-Identifier: MIT
// asee_custom_stage: PerceptionPipeline with two stages of your own in its slots, a voxel grid
// (custom_stage/sorted_voxel_grid.hpp) and a normal estimator (custom_stage/plane_fit_normal.hpp),
// beside the library's crop, downsample, fusion, probe exclusion and outlier removal. Each
// stage describes its own settings, so this tool's flags (and validate_perception's ranges) come
// from the same visit_perception_settings as asee_normal's: the library's stages' flags, then
// --grid-leaf, --plane-radius and --plane-min-points; the replaced stages' --leaf and
// --estimator are gone. The estimator says which region it reads, so --roi-precrop works too.
// It runs on one synthetic frame pair of the simulated rig (a plane tilted TILT_DEG under the
// probe) and prints what the stages did; its last line is JSON.
// Exit codes: 0 a valid normal within --max-error-deg of the truth; 2 otherwise; 1 bad input.
#include "custom_stage/plane_fit_normal.hpp"
#include "custom_stage/sorted_voxel_grid.hpp"
#include "sim/tilted_plane.hpp"
#include "tool_cli.hpp"

#include <asee/pipeline/perception_pipeline.hpp>
#include <asee/pipeline/perception_settings.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace {

constexpr const char* kTool = "asee_custom_stage";

using Perception = asee::PerceptionPipeline<asee::ZCrop, asee::Downsample, asee::Fusion, asee::ProbeExclusion,
                                            custom::SortedVoxelGrid, asee::StatisticalOutlierRemoval,
                                            custom::PlaneFitNormal>;

}  // namespace

int main(int argc, char** argv) {
  using namespace asee;
  namespace cli = asee::tool;
  double tilt_deg = 20.0, max_error_deg = 1.0;
  Perception p;
  CLI::App app{"asee_custom_stage: a perception pipeline with a voxel grid and a normal estimator of its own, "
               "on a synthetic frame pair",
               kTool};
  cli::configure(app);
  app.add_option("--tilt", tilt_deg, "tilt of the plane's normal off the probe axis, about probe x [deg]")
      ->check(cli::number_in(0, 60))
      ->capture_default_str();
  app.add_option("--max-error-deg", max_error_deg, "largest error from the true normal that exits 0 [deg]")
      ->check(cli::number_in(0, 90))
      ->capture_default_str();
  cli::add_settings(app, [&p](auto&& f) { visit_perception_settings(p, f); }, "Stage options");
  cli::parse(app, argc, argv);
  if (const std::string why = validate_perception(p); !why.empty()) cli::fail(kTool, why + " (see --help)");

  // Ground truth: a plane through the probe tip whose normal is tilted about probe x.
  OrganizedCloud cam1, cam2;
  const Eigen::Vector3d truth_probe = sim::render_tilted_plane(tilt_deg, cam1, cam2, p.rig().cam1_T_cam2.cast<double>(),
                                                               p.rig().cam1_T_probe.cast<double>());

  const PerceptionResult& r = p.process(cam1, cam2);
  const StageCounts& c = r.counts;
  const NormalEstimate& e = r.estimate;
  std::printf("%s: a plane tilted %.1f deg under the probe, two simulated D405 frames (%zux%zu)\n", kTool, tilt_deg,
              cam1.width, cam1.height);
  std::printf("  fused %zu -> probe exclusion%s %zu -> sorted voxel grid (%.1f mm) %zu -> outlier removal %zu\n",
              c.fused, p.roi_precrop.enabled ? " and ROI pre-crop" : "", c.after_probe_exclusion,
              p.voxel_grid.settings.leaf * 1e3, c.after_voxel_grid, c.after_outlier_removal);
  const double error_deg =  // -1 without a valid normal
      e.valid() ? std::acos(std::min(1.0, e.normal_probe.cast<double>().dot(truth_probe))) * kDegPerRad<double> : -1.0;
  std::printf("  plane fit within %.1f mm of the axis: %s, %zu points, error %.3f deg\n", p.estimator.settings.radius * 1e3,
              to_string(e.status), e.points_used, error_deg);
  std::printf("{\"status\": \"%s\", \"error_deg\": %.4f, \"after_probe_exclusion\": %zu, \"after_voxel_grid\": %zu}\n",
              to_string(e.status), error_deg, c.after_probe_exclusion, c.after_voxel_grid);
  return e.valid() && error_deg <= max_error_deg ? 0 : 2;
}
