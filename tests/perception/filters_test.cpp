// SPDX-License-Identifier: MIT
// Voxel grid, kNN grid and statistical outlier removal against brute-force oracles.
#include <asee/perception/statistical_outlier_removal.hpp>
#include <asee/perception/voxel_grid.hpp>
#include <asee/search/grid_index.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

using namespace asee;

namespace {
std::vector<Eigen::Vector3f> noisy_surface(std::size_t n, std::uint64_t seed, float outlier_frac = 0.0f) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-0.1f, 0.1f);
  std::normal_distribution<float> g(0.0f, 0.0005f);
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < n; ++i) {
    const float x = u(rng), y = u(rng);
    Eigen::Vector3f p(x, y, 0.2f + 0.3f * x * x - 0.1f * y + g(rng));
    if (static_cast<float>(i % 1000) < outlier_frac * 1000.0f) p.z() += 0.02f + std::fabs(u(rng));
    pts.push_back(p);
  }
  return pts;
}
}  // namespace

TEST(VoxelGrid, MatchesBruteForceVoxelsAndCentroids) {
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    auto pts = noisy_surface(20000, seed);
    pts.push_back(Eigen::Vector3f(NAN, 0, 0));  // skipped
    VoxelGrid vg;
    vg.settings.leaf = 0.003f + 0.001f * static_cast<float>(seed);
    std::vector<Eigen::Vector3f> out;
    ASSERT_EQ(vg.apply(pts, out).status, Status::kOk);
    const float inv = 1.0f / vg.settings.leaf;
    std::map<std::array<int, 3>, std::pair<Eigen::Vector3d, int>> ref;
    for (const auto& p : pts) {
      if (!p.allFinite()) continue;
      const std::array<int, 3> k{int(std::floor(p.x() * inv)), int(std::floor(p.y() * inv)), int(std::floor(p.z() * inv))};
      auto& e = ref[k];
      if (e.second == 0) e.first.setZero();
      e.first += p.cast<double>();
      ++e.second;
    }
    ASSERT_EQ(out.size(), ref.size()) << "seed " << seed;
    // Every output centroid lies in a distinct reference voxel with the same centroid.
    for (const auto& c : out) {
      const Eigen::Vector3d ref_c = [&] {
        // The centroid's own voxel is the voxel of its points (convexity).
        const std::array<int, 3> k{int(std::floor(c.x() * inv)), int(std::floor(c.y() * inv)), int(std::floor(c.z() * inv))};
        auto it = ref.find(k);
        return it == ref.end() ? Eigen::Vector3d::Constant(1e9) : Eigen::Vector3d(it->second.first / it->second.second);
      }();
      EXPECT_LT((c.cast<double>() - ref_c).norm(), 1e-6) << "seed " << seed;
    }
  }
}

TEST(VoxelGrid, StatusOnBadInput) {
  VoxelGrid vg;
  std::vector<Eigen::Vector3f> out, none, nan{{NAN, NAN, NAN}};
  EXPECT_EQ(vg.apply(none, out).status, Status::kEmptyInput);
  EXPECT_EQ(vg.apply(nan, out).status, Status::kEmptyInput);
  vg.settings.leaf = 0.0f;
  EXPECT_EQ(vg.apply(nan, out).status, Status::kInvalidArgument);
  vg.settings.leaf = 1e-9f;
  std::vector<Eigen::Vector3f> wide{{-1, -1, -1}, {1, 1, 1}};
  EXPECT_EQ(vg.apply(wide, out).status, Status::kInvalidArgument);
}

TEST(GridIndex, KnnAndRadiusMatchBruteForce) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 6; ++trial) {
    auto pts = noisy_surface(3000, 100 + trial, 0.01f);
    GridIndex grid;
    const float cell = 0.002f * static_cast<float>(1 << trial);  // any cell size is exact
    ASSERT_EQ(grid.build(pts, cell), Status::kOk);
    std::vector<float> scratch, got(60);
    std::uniform_int_distribution<std::size_t> pick(0, pts.size() - 1);
    for (int q = 0; q < 50; ++q) {
      const Eigen::Vector3f p = pts[pick(rng)] + Eigen::Vector3f(0.001f, -0.002f, 0.0005f) * float(q % 3);
      std::vector<float> ref;
      for (const auto& o : pts) ref.push_back((o - p).squaredNorm());
      std::sort(ref.begin(), ref.end());
      const std::size_t k = 1 + static_cast<std::size_t>(q);
      ASSERT_EQ(grid.knn_sq_dists(p, k, scratch, got.data()), k);
      for (std::size_t j = 0; j < k; ++j) EXPECT_NEAR(got[j], ref[j], 1e-9f) << "cell " << cell << " k " << k;
      const float r = 0.004f;
      std::size_t in = 0;
      grid.for_each_in_radius(p, r, [&](std::uint32_t id, float d2) {
        EXPECT_LE(d2, r * r);
        EXPECT_NEAR((pts[id] - p).squaredNorm(), d2, 1e-9f);
        ++in;
      });
      EXPECT_EQ(in, static_cast<std::size_t>(std::upper_bound(ref.begin(), ref.end(), r * r) - ref.begin()));
    }
  }
}

TEST(StatisticalOutlierRemoval, MatchesBruteForceMeanDistancesAndThreshold) {
  auto pts = noisy_surface(4000, 3, 0.02f);
  StatisticalOutlierRemoval sor;
  std::vector<std::uint32_t> kept;
  ASSERT_EQ(sor.apply(pts, kept).status, Status::kOk);
  const std::size_t k = sor.settings.k;
  std::vector<double> md(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::vector<float> d;
    for (std::size_t j = 0; j < pts.size(); ++j) d.push_back((pts[j] - pts[i]).squaredNorm());
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    double s = 0;
    for (std::size_t j = 0; j <= k; ++j) s += std::sqrt(double(d[j]));
    md[i] = s / double(k);
    EXPECT_NEAR(sor.mean_distances()[i], md[i], 1e-7) << i;
  }
  double mean = 0, sq = 0;
  for (double v : md) mean += v, sq += v * v;
  const double n = double(md.size());
  const double thr = mean / n + std::sqrt((sq - mean * mean / n) / (n - 1));
  EXPECT_NEAR(sor.threshold(), thr, 1e-8);
  std::size_t j = 0;
  for (std::size_t i = 0; i < md.size(); ++i) {
    if (std::fabs(md[i] - thr) < 1e-6) {  // within 1e-6 of the threshold: either is acceptable
      if (j < kept.size() && kept[j] == i) ++j;
      continue;
    }
    const bool expect_kept = md[i] <= thr;
    const bool is_kept = j < kept.size() && kept[j] == i;
    EXPECT_EQ(is_kept, expect_kept) << i;
    j += is_kept;
  }
  // The lifted outliers are the ones removed.
  EXPECT_LT(kept.size(), pts.size() - 60);
}

TEST(StatisticalOutlierRemoval, SmallAndBadInputs) {
  StatisticalOutlierRemoval sor;
  std::vector<std::uint32_t> kept;
  std::vector<Eigen::Vector3f> one{{0, 0, 0}}, few{{0, 0, 0}, {0.01f, 0, 0}, {0, 0.01f, 0}, {1, 1, 1}};
  EXPECT_EQ(sor.apply({}, kept).status, Status::kEmptyInput);
  EXPECT_EQ(sor.apply(one, kept).status, Status::kTooFewPoints);
  EXPECT_EQ(sor.apply(few, kept).status, Status::kOk);  // k clamps to n - 1
  EXPECT_EQ(kept.size(), 3u);                             // the far point goes
  // A hole is skipped as PCL skips it: in no statistic, nobody's neighbour, and kept; the
  // finite points are judged exactly as without it.
  few.insert(few.begin() + 1, Eigen::Vector3f(NAN, 0, 0));
  ASSERT_EQ(sor.apply(few, kept).status, Status::kOk);
  EXPECT_EQ(kept, (std::vector<std::uint32_t>{0, 1, 2, 3}));  // the far point (now 4) goes
  EXPECT_EQ(sor.mean_distances().size(), few.size());
  EXPECT_EQ(sor.mean_distances()[1], 0.0f);
  std::vector<Eigen::Vector3f> holes(3, Eigen::Vector3f(NAN, NAN, NAN));
  EXPECT_EQ(sor.apply(holes, kept).status, Status::kEmptyInput);  // no finite point
  holes.push_back({0, 0, 0});
  EXPECT_EQ(sor.apply(holes, kept).status, Status::kTooFewPoints);
}
