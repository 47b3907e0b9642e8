// SPDX-License-Identifier: MIT
// The opt-in two-thread stages against the one-thread ones: the worker's fork-join contract,
// the outlier removal's distances, threshold and kept points, and the whole pipeline's normal.
#include <asee/parallel/parallel_pipeline.hpp>
#include <gtest/gtest.h>

#include "sim/scenes.hpp"
#include "support/rig_scenes.hpp"

#include <atomic>
#include <cmath>
#include <random>
#include <stdexcept>
#include <thread>

using namespace asee;

TEST(WorkerThread, RunsBothHalvesOnTwoThreadsEveryTime) {
  WorkerThread w;
  long ran[2] = {0, 0};
  std::thread::id who[2];
  auto f = [&](int p) {
    ++ran[p];
    who[p] = std::this_thread::get_id();
  };
  for (int i = 0; i < 2000; ++i) w.run(f);
  EXPECT_EQ(ran[0], 2000);
  EXPECT_EQ(ran[1], 2000);  // run() returned only after the helper's half, every time
  EXPECT_EQ(who[0], std::this_thread::get_id());
  EXPECT_NE(who[1], std::this_thread::get_id());
}

TEST(WorkerThread, RethrowsTheHelpersExceptionAndKeepsWorking) {
  WorkerThread w;
  auto bad = [](int p) {
    if (p == 1) throw std::runtime_error("helper failed");
  };
  EXPECT_THROW(w.run(bad), std::runtime_error);
  int sum = 0;
  std::atomic<int> helper{0};
  auto good = [&](int p) {
    if (p == 0) {
      sum += 1;
    } else {
      helper += 2;
    }
  };
  w.run(good);
  EXPECT_EQ(sum + helper.load(), 3);
}

namespace {
// The voxel grid's output on the benchmark scene (torso-like ellipsoid, probe in view), and a
// noisy curved patch with far outliers: the clouds the stage sees in a frame.
std::vector<std::vector<Eigen::Vector3f>> clouds() {
  std::vector<std::vector<Eigen::Vector3f>> out;
  sim::Scene scene;
  const Eigen::Isometry3d cam1_T_probe = asee2::cam1_T_probe<double>();
  sim::add_torso(scene, cam1_T_probe, 0.5, 0.2, 0.1);  // render_pair adds the probe body
  OrganizedCloud c1, c2;
  test::render_pair(scene, c1, c2, 42);
  PerceptionPipeline<> p;
  std::vector<std::uint32_t> i1, i2, s1, s2;
  FusedCloud fused;
  std::vector<Eigen::Vector3f> voxels;
  p.crop.apply(c1, i1);
  p.crop.apply(c2, i2);
  p.downsample.apply(i1, s1);
  p.downsample.apply(i2, s2);
  p.fusion.apply(c1, s1, c2, s2, p.rig().cam1_T_cam2, fused);
  p.probe_exclusion.apply(fused, p.rig().cam1_T_probe);
  p.voxel_grid.apply(fused, voxels);
  out.push_back(voxels);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-0.08f, 0.08f);
  std::vector<Eigen::Vector3f> patch;
  for (int i = 0; i < 6000; ++i) {
    const float x = u(rng), y = u(rng);
    patch.emplace_back(x, y, 0.2f + 0.4f * x * x + 0.001f * u(rng) + (i % 97 == 0 ? 0.03f + std::fabs(u(rng)) : 0.0f));
  }
  out.push_back(patch);
  return out;
}
}  // namespace

TEST(ParallelStatisticalOutlierRemoval, MatchesTheOneThreadStage) {
  StatisticalOutlierRemoval one;
  ParallelStatisticalOutlierRemoval two;
  for (const auto& cloud : clouds()) {
    for (int frame = 0; frame < 2; ++frame) {  // the second frame starts from the first's k-th distance
      std::vector<std::uint32_t> k1, k2;
      const StageResult r1 = one.apply(cloud, k1), r2 = two.apply(cloud, k2);
      ASSERT_EQ(r1.status, Status::kOk);
      ASSERT_EQ(r2.status, Status::kOk);
      ASSERT_EQ(one.mean_distances().size(), cloud.size());
      ASSERT_EQ(two.mean_distances().size(), cloud.size());
      // The same k neighbours; the float sum of their k roots may round differently (sixteen
      // lanes and a sorted band, split where each part's guess put it): k ulps of the mean.
      const double kk = static_cast<double>(one.settings.k);
      double worst = 0.0;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        const double a = one.mean_distances()[i], b = two.mean_distances()[i];
        ASSERT_NEAR(b, a, 2.0 * kk * 0x1p-24 * a) << "point " << i;
        worst = std::max(worst, std::fabs(b - a));
      }
      EXPECT_NEAR(two.threshold(), one.threshold(), 2.0 * kk * 0x1p-24 * one.threshold() + 1e-12);
      // Kept points: the same, except any within that rounding of the threshold.
      const double band = 2.0 * kk * 0x1p-24 * one.threshold() + worst;
      std::vector<char> in1(cloud.size(), 0), in2(cloud.size(), 0);
      for (auto i : k1) in1[i] = 1;
      for (auto i : k2) in2[i] = 1;
      std::size_t removed = 0;
      for (std::size_t i = 0; i < cloud.size(); ++i) {
        removed += in1[i] == 0;
        if (in1[i] != in2[i]) {
          EXPECT_LE(std::fabs(one.mean_distances()[i] - one.threshold()), band) << "point " << i;
        }
      }
      EXPECT_GT(removed, 0u);  // the clouds have outliers: the comparison is not vacuous
    }
  }
}

TEST(ParallelStatisticalOutlierRemoval, SmallAndDegenerateCloudsAsTheOneThreadStage) {
  // Fewer points than k + 1, every point in one grid cell (one part gets no cell), bad input.
  std::vector<std::vector<Eigen::Vector3f>> cases;
  cases.push_back({});
  cases.push_back({Eigen::Vector3f(0, 0, 0.1f)});
  cases.push_back({Eigen::Vector3f(0, 0, 0.1f), Eigen::Vector3f(0.01f, 0, 0.1f), Eigen::Vector3f(0, 0.02f, 0.1f)});
  std::vector<Eigen::Vector3f> same(80, Eigen::Vector3f(0.01f, 0.02f, 0.2f));
  same.back() = Eigen::Vector3f(0.01f, 0.02f, 0.2001f);
  cases.push_back(same);
  cases.push_back({Eigen::Vector3f(0, 0, 0.1f), Eigen::Vector3f(NAN, 0, 0.1f), Eigen::Vector3f(0, 1, 0.1f)});
  for (std::size_t c = 0; c < cases.size(); ++c) {
    StatisticalOutlierRemoval one;
    ParallelStatisticalOutlierRemoval two;
    std::vector<std::uint32_t> k1, k2;
    const StageResult r1 = one.apply(cases[c], k1), r2 = two.apply(cases[c], k2);
    EXPECT_EQ(r2.status, r1.status) << "case " << c;
    EXPECT_EQ(k2, k1) << "case " << c;
    if (r1.status == Status::kOk) {
      EXPECT_EQ(two.mean_distances(), one.mean_distances()) << "case " << c;
    }
  }
}

TEST(ParallelPerceptionPipeline, GivesTheDefaultPipelinesNormalAndCounts) {
  for (double deg : {5.0, 20.0, 45.0}) {
    sim::Scene scene;
    test::add_plane_under_tip(scene, test::tilted_normal_probe(deg, {1, 0.4, 0}), 0.005);
    OrganizedCloud c1, c2;
    test::render_pair(scene, c1, c2, 7);
    PerceptionPipeline<> one;
    ParallelPerceptionPipeline two;
    ParallelPerceptionPipeline copy = two;  // a copy runs with its own helper thread
    for (int frame = 0; frame < 3; ++frame) {
      const PerceptionResult& a = one.process(c1, c2);
      const PerceptionResult& b = two.process(c1, c2);
      const PerceptionResult& d = copy.process(c1, c2);
      ASSERT_TRUE(a.estimate.valid()) << deg << " " << to_string(a.estimate.status);
      ASSERT_TRUE(b.estimate.valid()) << deg;
      ASSERT_TRUE(d.estimate.valid()) << deg;
      EXPECT_EQ(b.counts.after_voxel_grid, a.counts.after_voxel_grid);
      EXPECT_EQ(b.counts.after_outlier_removal, a.counts.after_outlier_removal) << deg;
      const double err = test::angle_deg(a.estimate.normal_probe.cast<double>(), b.estimate.normal_probe.cast<double>());
      EXPECT_LT(err, 1e-3) << deg;  // float rounding of a few sums, not a different cloud
      EXPECT_EQ(d.estimate.normal_probe, b.estimate.normal_probe);
    }
  }
}
