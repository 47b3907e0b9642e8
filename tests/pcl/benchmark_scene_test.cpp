// SPDX-License-Identifier: MIT
// The latency work's accuracy goal: on the benchmark's scenes (asee_bench's frame: a broad
// abdomen pressed by the probe, skin filling both views, at the A-SEE 2.0 rig geometry,
// 848 x 480; and three poses of a smaller torso), the library's default pipeline is no less
// accurate against the simulator's ground-truth normal than the stock PCL chain the benchmark
// times beside it (benchmarks/pcl_reference_chain.hpp, the same parameters). And the frame is
// as large as the benchmark says.
#include <asee/pcl/point_traits.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>

#include "bench_scene.hpp"
#include "pcl_reference_chain.hpp"
#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"

#include <cmath>
#include <cstdio>
#include <algorithm>

using namespace asee;

namespace {

double angle_between_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / 3.14159265358979323846;
}

struct Pose {
  double azimuth, elevation, tilt;  // [rad], as sim::add_torso takes them
};

}  // namespace

namespace {

struct Errors {
  double asee, roi, pcl;  // [deg] against the truth: full chain, ROI pre-crop, PCL chain
};

Errors errors(const OrganizedCloud& c1, const OrganizedCloud& c2, const Eigen::Vector3d& truth_probe) {
  bench::Cloud::Ptr p1(new bench::Cloud), p2(new bench::Cloud);
  bench::to_pcl(c1, *p1);
  bench::to_pcl(c2, *p2);
  PerceptionPipeline<> asee, asee_roi;  // BM_Frame/asee_full_chain, and BM_Frame/asee: the ROI pre-crop on
  asee_roi.roi_precrop.enabled = true;
  const PerceptionResult& r = asee.process(p1, p2);
  EXPECT_TRUE(r.estimate.valid()) << to_string(r.estimate.status);
  const PerceptionResult& rr = asee_roi.process(p1, p2);
  EXPECT_TRUE(rr.estimate.valid()) << to_string(rr.estimate.status);
  const Eigen::Vector3f ref = bench::pcl_reference_chain(p1, p2, bench::PclChainSettings{});
  EXPECT_GT(ref.norm(), 0.5f) << "the PCL chain found no normal";
  return {angle_between_deg(r.estimate.normal_probe.cast<double>(), truth_probe),
          angle_between_deg(rr.estimate.normal_probe.cast<double>(), truth_probe),
          angle_between_deg(ref.cast<double>(), truth_probe)};
}

}  // namespace

TEST(BenchmarkScenes, DefaultPipelineIsNoLessAccurateThanThePclChain) {
  // asee_bench's frame, then three poses of the smaller torso, rigid skin.
  const Pose poses[] = {{0.5, 0.2, 0.1}, {0.0, 0.0, 0.25}, {-0.7, 0.3, 0.4}};
  const Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>();
  double sum_asee = 0.0, sum_pcl = 0.0;
  for (int i = -1; i < 3; ++i) {
    OrganizedCloud c1, c2;
    Eigen::Vector3d truth_probe;
    if (i < 0) {
      truth_probe = bench::render_bench_scene(c1, c2);
    } else {
      const Pose& pose = poses[i];
      sim::Scene scene;
      truth_probe = sim::add_torso(scene, cam1_T_probe, pose.azimuth, pose.elevation, pose.tilt);
      sim::add_probe_body(scene, cam1_T_probe);
      sim::DepthCamera cam;
      cam.intrinsics = sim::d405_intrinsics(848, 480);
      std::mt19937_64 rng(42);
      cam.render_cloud(scene, Eigen::Isometry3d::Identity(), c1, rng);
      cam.render_cloud(scene, asee2::cam1_T_cam2<double>(), c2, rng);
    }
    const Errors e = errors(c1, c2, truth_probe);
    std::printf("%s %d: asee %.3f deg (ROI pre-crop %.3f deg), PCL chain %.3f deg\n", i < 0 ? "bench frame" : "pose", i,
                e.asee, e.roi, e.pcl);
    // "No worse", allowing the float rounding of two float pipelines (1e-6 rad ~ 6e-5 deg).
    EXPECT_LE(e.roi, e.pcl + 1e-4) << "ROI pre-crop, scene " << i;
    EXPECT_LE(e.asee, e.pcl + 1e-4) << "scene " << i;
    sum_asee += e.asee;
    sum_pcl += e.pcl;
  }
  EXPECT_LE(sum_asee, sum_pcl);
}

// asee_bench's frame fills both views: over nine tenths of each camera's pixels lie within the
// z-crop, and the stages leave at least 12k voxels of 4 mm. (The bound: at the crop's 25 cm the
// two views' union spans 0.50 x 0.41 m, 12.7k voxel faces; a curved skin adds its slope. Smooth
// skins that fill the views, of 15-60 cm radii, give 10-13.7k here.)
TEST(BenchmarkScenes, BenchFrameFillsTheViews) {
  OrganizedCloud c1, c2;
  bench::render_bench_scene(c1, c2);
  PerceptionPipeline<> p;
  const PerceptionResult& r = p.process(c1, c2);
  ASSERT_TRUE(r.estimate.valid()) << to_string(r.estimate.status);
  std::printf("in %zu + %zu, cropped %zu + %zu, voxels %zu, after outlier removal %zu\n", r.counts.cam1_in,
              r.counts.cam2_in, r.counts.cam1_cropped, r.counts.cam2_cropped, r.counts.after_voxel_grid,
              r.counts.after_outlier_removal);
  EXPECT_GT(r.counts.cam1_cropped * 10, r.counts.cam1_in * 9);
  EXPECT_GT(r.counts.cam2_cropped * 10, r.counts.cam2_in * 9);
  EXPECT_FLOAT_EQ(p.voxel_grid.settings.leaf, 0.004f);
  EXPECT_GE(r.counts.after_voxel_grid, 12000u);
}

// The stated option roi_precrop (perception_pipeline.hpp) against the full chain, on asee_bench's
// scene (the pressed abdomen; the seeds vary the sampling) and a forearm under the same pressed
// probe (the seeds vary the noise too). What it can change: the outlier removal's threshold
// (mean + sigma over the cloud, which the crop shrinks). Measured here at the 5 cm default
// margin: abdomen 0.010 deg mean, 0.012 deg max; forearm 0.08 / 0.17 deg (offline over seeds
// 1-10, the abdomen's noise varied too: 0.03 / 0.08). The full chain's own seed-to-seed spread is
// 0.08 deg rms (abdomen) and 0.11 (forearm), and D405 noise alone moves this estimator by
// 0.86 deg (a torso) and 0.15 deg (forearm) on average (tests/sim/tip_normal_d405_test.cpp).
// Held to: mean <= 0.15 deg and max <= 0.5 deg per scene, and the error against the simulator's
// truth no more than 0.05 deg worse on average (measured: -0.005 abdomen, +0.04 forearm).
TEST(BenchmarkScenes, RoiPrecropNormalAgreesWithTheFullChain) {
  for (int scene_kind = 0; scene_kind < 2; ++scene_kind) {
    double sum = 0.0, worst = 0.0, err_full = 0.0, err_roi = 0.0;
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      OrganizedCloud c1, c2;
      Eigen::Vector3d truth;
      if (scene_kind == 0) {
        truth = bench::render_bench_scene(c1, c2);  // asee_bench's frame; the seeds vary the sampling
      } else {
        const auto arm = [](sim::Scene& sc, const Eigen::Isometry3d& T) { return sim::add_forearm(sc, T, 0.01); };
        truth = bench::render_pressed_scene(arm, c1, c2, 100 + seed);  // 1 cm off the ridge, noise seeds
      }
      PerceptionPipeline<> full, roi;
      full.downsample.settings.seed = roi.downsample.settings.seed = 0x5eed + seed * 7919;
      roi.roi_precrop.enabled = true;
      const PerceptionResult& rf = full.process(c1, c2);
      const PerceptionResult& rr = roi.process(c1, c2);
      ASSERT_TRUE(rf.estimate.valid() && rr.estimate.valid()) << to_string(rr.estimate.status);
      // The crop only drops points: what leaves the probe exclusion is a subsequence of the full chain's.
      const FusedCloud &ff = full.fused_cloud(), &fr = roi.fused_cloud();
      std::size_t j = 0;
      for (std::size_t i = 0; i < fr.size(); ++i) {
        while (j < ff.size() && ff.points[j] != fr.points[i]) ++j;
        ASSERT_LT(j, ff.size()) << "point " << i << " of the cropped cloud is not the full chain's";
      }
      EXPECT_LT(rr.counts.after_voxel_grid, rf.counts.after_voxel_grid * 3 / 4);
      const Eigen::Vector3d nf = rf.estimate.normal_probe.cast<double>(), nr = rr.estimate.normal_probe.cast<double>();
      const double d = angle_between_deg(nf, nr);
      std::printf("%s seed %d: on vs off %.4f deg; voxels %zu -> %zu\n", scene_kind == 0 ? "abdomen" : "forearm",
                  static_cast<int>(seed), d, rf.counts.after_voxel_grid, rr.counts.after_voxel_grid);
      sum += d;
      worst = std::max(worst, d);
      err_full += angle_between_deg(nf, truth);
      err_roi += angle_between_deg(nr, truth);
      ++n;
    }
    std::printf("%s: on vs off mean %.4f, max %.4f deg; error vs truth full %.3f, roi %.3f deg\n",
                scene_kind == 0 ? "abdomen" : "forearm", sum / n, worst, err_full / n, err_roi / n);
    EXPECT_LE(sum / n, 0.15);
    EXPECT_LE(worst, 0.5);
    EXPECT_LE(err_roi / n, err_full / n + 0.05);
  }
}
