// SPDX-License-Identifier: MIT
// The Open3D reference chain (benchmarks/open3d_reference_chain.hpp, BM_Frame/open3d_reference)
// computes what the PCL reference chain computes, on asee_bench's scene. The two are the same
// algorithm with the same parameters and differ in two things that move the ROI-averaged normal:
// which points the random samples keep (std::rand against std::mt19937), and where the voxel grid
// lies (PCL's at the origin, Open3D's at the cloud's minimum minus half a leaf: another phase,
// which shifts every centroid and which voxels fall in the ROI). Kd-trees and float against double
// change nothing measurable next to those. So the tolerance is the PCL chain's own spread over
// both, measured here: K = 8 runs with other seeds and the grid moved by sub-leaf offsets (the
// input translated, the rig transforms with it, so only the grid phase changes). A normal drawn
// from the same distribution lies within twice the largest deviation of those K from their mean
// direction (for Gaussian-like noise that largest deviation is already ~2 sigma).
#include <asee/pipeline/perception_pipeline.hpp>
#include <gtest/gtest.h>

#include "bench_scene.hpp"
#include "open3d_reference_chain.hpp"
#include "pcl_reference_chain.hpp"
#include "sim/depth_camera.hpp"
#include "sim/scenes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace asee;

namespace {

double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  const Eigen::Vector3d x = a.cast<double>(), y = b.cast<double>();
  return std::atan2(x.cross(y).norm(), x.dot(y)) * 180.0 / 3.14159265358979323846;
}

// The PCL chain with its voxel grid moved by t [m] against the points: cam1's points are translated
// by t and cam2's by t.z along its own z, and the crop limits and rig transforms follow, so every
// other stage sees the same geometry.
Eigen::Vector3f pcl_chain_moved_grid(const bench::Cloud& cam1, const bench::Cloud& cam2, bench::ReferenceChainSettings s,
                                     const Eigen::Vector3f& t) {
  Eigen::Isometry3f shift1 = Eigen::Isometry3f::Identity(), shift2 = Eigen::Isometry3f::Identity();
  shift1.translation() = t;
  shift2.translation() = Eigen::Vector3f(0.0f, 0.0f, t.z());
  bench::Cloud::Ptr a(new bench::Cloud), b(new bench::Cloud);
  pcl::transformPointCloud(cam1, *a, shift1.matrix());
  pcl::transformPointCloud(cam2, *b, shift2.matrix());
  s.z_min += t.z();
  s.z_max += t.z();
  s.cam1_T_cam2 = shift1 * s.cam1_T_cam2 * shift2.inverse();
  s.cam1_T_probe = shift1 * s.cam1_T_probe;
  return bench::pcl_reference_chain(a, b, s);
}

}  // namespace

TEST(BenchmarkScenes, Open3dChainAgreesWithThePclChain) {
  // asee_bench's scene (benchmarks/bench_scene.hpp).
  OrganizedCloud c1, c2;
  const Eigen::Vector3d truth = bench::render_bench_scene(c1, c2);
  bench::Cloud::Ptr p1(new bench::Cloud), p2(new bench::Cloud);
  bench::to_pcl(c1, *p1);
  bench::to_pcl(c2, *p2);
  open3d::geometry::PointCloud o1, o2;
  bench::to_open3d(c1, o1);
  bench::to_open3d(c2, o2);
  bench::use_one_open3d_thread();

  bench::ReferenceChainSettings s;  // seed 1, as the benchmark runs both chains
  std::size_t used_o3d = 0, used_pcl = 0;
  const Eigen::Vector3f o3d = bench::open3d_reference_chain(o1, o2, s, &used_o3d);
  ASSERT_GT(o3d.norm(), 0.5f) << "the Open3D chain found no normal";
  EXPECT_EQ(bench::open3d_reference_chain(o1, o2, s), o3d) << "seeded: a second frame gives the same normal";

  // The PCL chain over K seeds and grid phases (k / K and 3k / K, 5k / K of a leaf mod 1): its spread.
  constexpr int kRuns = 8;
  std::vector<Eigen::Vector3f> pcl;
  Eigen::Vector3f mean = Eigen::Vector3f::Zero();
  for (int k = 0; k < kRuns; ++k) {
    s.seed = static_cast<unsigned>(1 + k);
    const auto phase = [&](int m) { return s.leaf * static_cast<float>((m * k) % kRuns) / kRuns; };
    pcl.push_back(k == 0 ? bench::pcl_reference_chain(p1, p2, s, &used_pcl)
                         : pcl_chain_moved_grid(*p1, *p2, s, Eigen::Vector3f(phase(1), phase(3), phase(5))));
    ASSERT_GT(pcl.back().norm(), 0.5f) << "the PCL chain found no normal (run " << k << ")";
    mean += pcl.back();
  }
  mean.normalize();
  double spread = 0.0;
  for (const Eigen::Vector3f& n : pcl) spread = std::max(spread, angle_deg(n, mean));
  const double tolerance = 2.0 * spread;
  const Eigen::Vector3f truth_f = truth.cast<float>();
  std::printf("PCL chain: seed 1 %.4f deg from truth (%zu ROI normals); spread over %d seeds and grid phases "
              "%.4f deg\n", angle_deg(pcl[0], truth_f), used_pcl, kRuns, spread);
  std::printf("Open3D chain: %.4f deg from truth (%zu ROI normals); %.4f deg from the PCL mean, %.4f deg from "
              "PCL seed 1; tolerance %.4f deg\n",
              angle_deg(o3d, truth_f), used_o3d, angle_deg(o3d, mean), angle_deg(o3d, pcl[0]), tolerance);
  ASSERT_GT(spread, 0.0) << "the runs drew the same samples";
  EXPECT_LE(angle_deg(o3d, mean), tolerance);
}
