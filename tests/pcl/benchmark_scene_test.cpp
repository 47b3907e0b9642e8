// SPDX-License-Identifier: MIT
// The latency work's accuracy goal: on the benchmark's scenes (asee_bench's torso under the probe at the
// A-SEE 2.0 rig geometry, 848 x 480, and two other poses of it), the library's default pipeline
// is no less accurate against the simulator's ground-truth normal than the stock PCL chain the
// benchmark times beside it (benchmarks/pcl_reference_chain.hpp, the same parameters).
#include <asee/pcl/point_traits.hpp>
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>

#include "pcl_reference_chain.hpp"
#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"

#include <cmath>
#include <cstdio>

using namespace asee;

namespace {

double angle_between_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / 3.14159265358979323846;
}

struct Pose {
  double azimuth, elevation, tilt;  // [rad], as sim::add_torso takes them
};

}  // namespace

TEST(BenchmarkScenes, DefaultPipelineIsNoLessAccurateThanThePclChain) {
  // The first pose is asee_bench's scene (benchmarks/bench_frame.cpp: 0.5, 0.2, 0.1).
  const Pose poses[] = {{0.5, 0.2, 0.1}, {0.0, 0.0, 0.25}, {-0.7, 0.3, 0.4}};
  const Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>();
  double sum_asee = 0.0, sum_pcl = 0.0;
  for (const Pose& pose : poses) {
    sim::Scene scene;
    const Eigen::Vector3d truth_probe = sim::add_torso(scene, cam1_T_probe, pose.azimuth, pose.elevation, pose.tilt);
    sim::add_probe_body(scene, cam1_T_probe);
    sim::DepthCamera cam;
    cam.intrinsics = sim::d405_intrinsics(848, 480);
    std::mt19937_64 rng(42);
    OrganizedCloud c1, c2;
    cam.render_cloud(scene, Eigen::Isometry3d::Identity(), c1, rng);
    cam.render_cloud(scene, asee2::cam1_T_cam2<double>(), c2, rng);
    bench::Cloud::Ptr p1(new bench::Cloud), p2(new bench::Cloud);
    bench::to_pcl(c1, *p1);
    bench::to_pcl(c2, *p2);

    PerceptionPipeline<> asee;  // BM_Frame/asee: the default pipeline
    const PerceptionResult& r = asee.process(p1, p2);
    ASSERT_TRUE(r.estimate.valid()) << to_string(r.estimate.status);
    const Eigen::Vector3f ref = bench::pcl_reference_chain(p1, p2, bench::PclChainSettings{});
    ASSERT_GT(ref.norm(), 0.5f) << "the PCL chain found no normal";

    const double e_asee = angle_between_deg(r.estimate.normal_probe.cast<double>(), truth_probe);
    const double e_pcl = angle_between_deg(ref.cast<double>(), truth_probe);
    std::printf("pose (%.2f, %.2f, %.2f): asee %.3f deg, PCL chain %.3f deg\n", pose.azimuth, pose.elevation,
                pose.tilt, e_asee, e_pcl);
    // "No worse", allowing the float rounding of two float pipelines (1e-6 rad ~ 6e-5 deg).
    EXPECT_LE(e_asee, e_pcl + 1e-4) << "pose " << pose.azimuth << ", " << pose.elevation << ", " << pose.tilt;
    sum_asee += e_asee;
    sum_pcl += e_pcl;
  }
  EXPECT_LE(sum_asee, sum_pcl);
}
