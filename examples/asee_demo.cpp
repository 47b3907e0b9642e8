// SPDX-License-Identifier: MIT
// asee_demo: the perception stages on one synthetic frame pair from the simulated A-SEE 2.0 rig
// (two D405s, a plane tilted under the probe), printing what each stage did.
#include <asee/asee.hpp>
#include <asee/pipeline/perception_pipeline.hpp>

#include "sim/tilted_plane.hpp"
#include "tool_cli.hpp"

#include <cstdio>

int main(int argc, char** argv) {
  using namespace asee;
  double tilt_deg = 20.0;
  CLI::App cl{"asee_demo: the perception stages on one synthetic frame pair of the simulated rig", "asee_demo"};
  tool::configure(cl);
  cl.add_option("TILT_DEG", tilt_deg, "tilt of the plane's normal off the probe axis [deg]")
      ->check(tool::number_in(0, 60))
      ->capture_default_str();
  tool::parse(cl, argc, argv);
  // Ground truth: a plane through the probe tip whose normal is tilted about probe x.
  OrganizedCloud cam1, cam2;
  const Eigen::Vector3d truth_probe = sim::render_tilted_plane(tilt_deg, cam1, cam2);

  PerceptionPipeline<> pipeline;  // the paper's chain with its defaults
  pipeline.estimator.settings.method = NormalMethod::kPaper;
  const PerceptionResult& r = pipeline.process(cam1, cam2);
  const StageCounts& c = r.counts;
  std::printf("asee %s demo: two simulated D405 frames (%zux%zu) of a plane tilted %.1f deg under the probe\n",
              ASEE_VERSION_STRING, cam1.width, cam1.height, tilt_deg);
  std::printf("  a. depth -> cloud      cam1 %7zu px   cam2 %7zu px\n", c.cam1_in, c.cam2_in);
  std::printf("  b. z-crop [%.2f, %.2f] m  cam1 %7zu      cam2 %7zu\n", pipeline.crop.settings.z_min,
              pipeline.crop.settings.z_max, c.cam1_cropped, c.cam2_cropped);
  std::printf("  c. downsample <= %zu  cam1 %7zu      cam2 %7zu\n", pipeline.downsample.settings.max_points,
              c.cam1_sampled, c.cam2_sampled);
  std::printf("  d. fusion (cam2 -> cam1)          %7zu points\n", c.fused);
  std::printf("  e. probe exclusion box            %7zu points\n", c.after_probe_exclusion);
  std::printf("  f. voxel grid %.1f mm              %7zu voxels\n", pipeline.voxel_grid.settings.leaf * 1e3,
              c.after_voxel_grid);
  std::printf("  g. outlier removal k=%zu, %.1f sd   %7zu points\n", pipeline.outlier_removal.settings.k,
              pipeline.outlier_removal.settings.std_mul, c.after_outlier_removal);
  const NormalEstimate& e = r.estimate;
  std::printf("  h. ROI %.0fx%.0f cm normal (eq. 1): %zu in ROI, %zu local normals, spread %.2f deg\n",
              2e2 * pipeline.estimator.settings.roi.half_x, 2e2 * pipeline.estimator.settings.roi.half_y,
              e.points_in_roi, e.points_used, e.spread_deg);
  std::printf("  i. status: %s\n", to_string(e.status));
  if (!e.valid()) return 2;
  const double err = std::acos(std::min(1.0, e.normal_probe.cast<double>().dot(truth_probe))) * kDegPerRad<double>;
  std::printf("  normal_probe = [%.4f, %.4f, %.4f], truth [%.4f, %.4f, %.4f], error %.3f deg, %.2f ms\n",
              e.normal_probe.x(), e.normal_probe.y(), e.normal_probe.z(), truth_probe.x(), truth_probe.y(),
              truth_probe.z(), err, r.timings.total * 1e3);
  return 0;
}
