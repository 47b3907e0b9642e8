// SPDX-License-Identifier: MIT
// The vectorised kernels against plain oracles. This file is built twice: as is (AVX2 / SSE2
// paths on x86-64) and with ASEE_NO_SIMD (the plain paths every other target uses), so both
// kinds of path meet the same checks.
#include <asee/perception/statistical_outlier_removal.hpp>
#include <asee/perception/voxel_grid.hpp>
#include <asee/perception/z_crop.hpp>
#include <asee/points/point_view.hpp>
#include <asee/search/knn_select.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

using namespace asee;

namespace {

// A cloud type without the xyz trait: ZCrop reads it point by point (the generic loop).
struct PointByPoint {
  const std::vector<Eigen::Vector3f>* pts;
};

}  // namespace

namespace asee::traits {
template <>
struct Traits<PointByPoint> {
  static std::size_t size(const PointByPoint& c) { return c.pts->size(); }
  static Eigen::Vector3f point(const PointByPoint& c, std::size_t i) { return (*c.pts)[i]; }
};
}  // namespace asee::traits

TEST(KnnSelect, SumAndKthMatchSortedDistances) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> u(-0.03f, 0.03f);
  KnnSelect ks;
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t m = 1 + static_cast<std::size_t>(rng() % 300);
    const std::size_t kq = 1 + static_cast<std::size_t>(rng() % m);
    std::vector<float> X, Y, Z;
    for (std::size_t j = 0; j < m; ++j) {
      // Every fifth trial snaps coordinates to a 1 mm lattice: many equal distances (ties).
      float x = u(rng), y = u(rng), z = 0.2f * u(rng);
      if (trial % 5 == 0) {
        x = std::round(x * 1000.0f) / 1000.0f;
        y = std::round(y * 1000.0f) / 1000.0f;
        z = 0.0f;
      }
      X.push_back(x);
      Y.push_back(y);
      Z.push_back(z);
    }
    const float qx = X[0], qy = Y[0], qz = Z[0];
    std::vector<float> d2;
    for (std::size_t j = 0; j < m; ++j) {
      const float dx = X[j] - qx, dy = Y[j] - qy, dz = Z[j] - qz;
      d2.push_back((dx * dx + dy * dy) + dz * dz);
    }
    std::sort(d2.begin(), d2.end());
    double want = 0.0;
    for (std::size_t j = 0; j < kq; ++j) want += std::sqrt(static_cast<double>(d2[j]));
    while (X.size() % KnnSelect::kLanes != 0) {
      X.push_back(KnnSelect::kPad);
      Y.push_back(KnnSelect::kPad);
      Z.push_back(KnnSelect::kPad);
    }
    // Guesses: none, exact, far too small, far too large, slightly off.
    const float exact = d2[kq - 1];
    for (float guess : {0.0f, exact, exact * 0.01f, exact * 100.0f + 1e-6f, exact * 1.2f}) {
      float kth = -1.0f;
      const double got = ks.sum_roots(X.data(), Y.data(), Z.data(), X.size(), qx, qy, qz, kq, guess, kth);
      ASSERT_EQ(kth, exact) << "trial " << trial << " guess " << guess;
      // Each root and each addition rounds once in float: |error| <= 2 kq 2^-24 of the sum.
      ASSERT_NEAR(got, want, 2.0 * static_cast<double>(kq) * 0x1p-24 * want + 1e-12) << "trial " << trial;
    }
  }
}

TEST(ZCrop, FastPathsMatchThePointByPointLoop) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-0.1f, 0.3f);
  const float bad[] = {NAN, INFINITY, -INFINITY};
  ZCrop crop;
  for (std::size_t n : {0u, 1u, 3u, 4u, 5u, 7u, 8u, 9u, 13u, 64u, 1001u}) {
    std::vector<Eigen::Vector3f> pts(n);
    for (std::size_t i = 0; i < n; ++i) {
      pts[i] = Eigen::Vector3f(u(rng), u(rng), u(rng));
      const auto r = rng() % 8;  // a non-finite coordinate in every lane position, x, y or z
      if (r < 3) pts[i][static_cast<int>(r)] = bad[rng() % 3];
      if (r == 3) pts[i].z() = crop.settings.z_max;  // bounds are inclusive
    }
    std::vector<std::uint32_t> ref, got3, got4;
    crop.apply(PointByPoint{&pts}, ref);
    crop.apply(pts, got3);  // stride 3 (Eigen::Vector3f)
    std::vector<float> four;
    for (const auto& p : pts) four.insert(four.end(), {p.x(), p.y(), p.z(), 7.0f});
    crop.apply(PointView<float>{four.data(), n, 4}, got4);  // stride 4 (PCL's layout)
    EXPECT_EQ(got3, ref) << n;
    EXPECT_EQ(got4, ref) << n;
    for (std::uint32_t i : ref) {
      EXPECT_TRUE(pts[i].allFinite());
      EXPECT_GE(pts[i].z(), crop.settings.z_min);
      EXPECT_LE(pts[i].z(), crop.settings.z_max);
    }
  }
}

TEST(VoxelGrid, FastPathsMatchThePointByPointLoop) {
  // Bounds and keys four points at a time (stride 3 and stride 4) against the generic loop:
  // the same voxels bit for bit, with negative coordinates, points on voxel faces (p = k leaf,
  // where floor decides), non-finite coordinates in every lane and sizes off multiples of four.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u(-0.06f, 0.06f);
  const float bad[] = {NAN, INFINITY, -INFINITY};
  VoxelGrid vg;
  for (std::size_t n : {1u, 3u, 4u, 5u, 7u, 9u, 64u, 1001u, 4003u}) {
    std::vector<Eigen::Vector3f> pts(n);
    for (std::size_t i = 0; i < n; ++i) {
      pts[i] = Eigen::Vector3f(u(rng), u(rng), 0.2f + u(rng));
      const auto r = rng() % 10;
      if (r < 3 && i > 0) pts[i][static_cast<int>(r)] = bad[rng() % 3];
      if (r == 3) pts[i].x() = vg.settings.leaf * static_cast<float>(static_cast<int>(rng() % 21) - 10);
      if (r == 4) pts[i].z() = vg.settings.leaf * 50.0f;
    }
    std::vector<Eigen::Vector3f> ref, got3, got4;
    const Status s_ref = vg.apply(PointByPoint{&pts}, ref).status;
    const Status s3 = vg.apply(pts, got3).status;
    std::vector<float> four;
    for (const auto& p : pts) four.insert(four.end(), {p.x(), p.y(), p.z(), 7.0f});
    const Status s4 = vg.apply(PointView<float>{four.data(), n, 4}, got4).status;
    EXPECT_EQ(s_ref, Status::kOk) << n;
    EXPECT_EQ(s3, s_ref) << n;
    EXPECT_EQ(s4, s_ref) << n;
    ASSERT_EQ(got3.size(), ref.size()) << n;
    ASSERT_EQ(got4.size(), ref.size()) << n;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      EXPECT_EQ(got3[i], ref[i]) << n << " voxel " << i;
      EXPECT_EQ(got4[i], ref[i]) << n << " voxel " << i;
    }
  }
}

TEST(VoxelGrid, DenseAndSortedPathsGivePclOrderAndCentroids) {
  // Two patches 10 m apart: the grid then exceeds the dense table and the points are sorted; a
  // patch alone uses the table. Both must list voxels by PCL's linear index with exact centroids.
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<float> u(0.0f, 0.05f);
  std::vector<Eigen::Vector3f> near, both;
  for (int i = 0; i < 4000; ++i) near.emplace_back(u(rng), u(rng), 0.2f + 0.1f * u(rng));
  both = near;
  for (int i = 0; i < 4000; ++i) both.emplace_back(10.0f + u(rng), 10.0f + u(rng), 0.2f + u(rng));
  for (const auto* cloud : {&near, &both}) {
    VoxelGrid vg;
    std::vector<Eigen::Vector3f> out;
    ASSERT_EQ(vg.apply(*cloud, out).status, Status::kOk);
    const float inv = 1.0f / vg.settings.leaf;
    auto cell = [inv](const Eigen::Vector3f& p) {
      return Eigen::Array3i(int(std::floor(p.x() * inv)), int(std::floor(p.y() * inv)), int(std::floor(p.z() * inv)));
    };
    Eigen::Array3i lo = cell((*cloud)[0]), hi = lo;
    for (const auto& p : *cloud) {
      lo = lo.min(cell(p));
      hi = hi.max(cell(p));
    }
    const Eigen::Array3i dim = hi - lo + 1;
    std::map<std::int64_t, std::pair<Eigen::Vector3d, int>> ref;  // ordered by PCL's linear index
    for (const auto& p : *cloud) {
      const Eigen::Array3i c = cell(p) - lo;
      auto& e = ref[c.x() + (std::int64_t{c.y()} + std::int64_t{c.z()} * dim.y()) * dim.x()];
      if (e.second == 0) e.first.setZero();
      e.first += p.cast<double>();
      ++e.second;
    }
    ASSERT_EQ(out.size(), ref.size());
    std::size_t i = 0;
    for (const auto& [key, e] : ref) {
      // A float mean of c coordinates of size X rounds by at most (c + 1) 2^-24 X per axis.
      const Eigen::Vector3d want = e.first / e.second;
      const double tol = 2.0 * (e.second + 1) * 0x1p-24 * want.cwiseAbs().maxCoeff() * std::sqrt(3.0);
      EXPECT_LE((out[i].cast<double>() - want).norm(), tol) << "voxel " << i;
      ++i;
    }
  }
}

TEST(StatisticalOutlierRemoval, MeanDistancesMatchBruteForceOnSparseEdges) {
  // A dense patch with a sparse fringe and a thin line leaving it: the fringe's and the line's
  // k nearest lie beyond the first block, so the search past the block (points outside it that
  // are closer than the block's k-th, and the ring-by-ring widening) runs; every mean distance
  // must still be exact.
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<float> u(-0.02f, 0.02f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 1500; ++i) pts.emplace_back(u(rng), u(rng), 0.2f);
  for (int i = 0; i < 40; ++i) pts.emplace_back(0.03f + 3.0f * u(rng), 3.0f * u(rng), 0.2f + u(rng));
  for (int i = 0; i < 120; ++i) pts.emplace_back(0.02f + 0.0008f * static_cast<float>(i), 0.001f * u(rng), 0.2f);
  StatisticalOutlierRemoval sor;
  std::vector<std::uint32_t> kept;
  for (int frame = 0; frame < 2; ++frame) {  // the second frame starts from the first's cell size
    ASSERT_EQ(sor.apply(pts, kept).status, Status::kOk);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      std::vector<double> d;
      for (std::size_t j = 0; j < pts.size(); ++j)
        if (j != i) d.push_back(static_cast<double>((pts[j] - pts[i]).norm()));
      std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(sor.settings.k), d.end());
      std::sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(sor.settings.k));
      double s = 0.0;
      for (std::size_t j = 0; j < sor.settings.k; ++j) s += d[j];
      EXPECT_NEAR(sor.mean_distances()[i], s / static_cast<double>(sor.settings.k), 2e-7) << i;
    }
  }
}

TEST(StatisticalOutlierRemoval, NoStateCarriesOverFromAHostileFrame) {
  // The cell edge follows the last frame's k-th distance. Whatever frame came before (all points
  // equal, two clusters 900 km apart, an extent the grid rejects, a microscopic cloud), the next
  // normal frame must give exactly what a fresh filter gives (any cell edge is exact; a bad one
  // must not make it fail or differ).
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<float> u(-0.05f, 0.05f);
  std::vector<Eigen::Vector3f> normal;
  for (int i = 0; i < 2000; ++i) normal.emplace_back(u(rng), u(rng), 0.2f + 0.1f * u(rng) * u(rng));
  std::vector<std::vector<Eigen::Vector3f>> hostile(5);
  hostile[0].assign(300, Eigen::Vector3f(0.1f, 0.1f, 0.2f));
  for (int i = 0; i < 300; ++i) hostile[1].emplace_back(i < 150 ? 0.0f : 9.0e5f, u(rng), u(rng));
  hostile[2] = {{-1.0e6f, 0, 0}, {1.0e6f, 0, 0}, {0, 0, 0}};
  for (int i = 0; i < 300; ++i) hostile[3].emplace_back(1e-9f * u(rng), 1e-9f * u(rng), 0.2f);
  // Ten points too few for their own k neighbours, 900 km from the rest: a huge carried edge.
  for (int i = 0; i < 310; ++i) hostile[4].emplace_back(i < 300 ? 0.0f : 9.0e5f, u(rng), u(rng));
  StatisticalOutlierRemoval fresh;
  std::vector<std::uint32_t> want, got;
  ASSERT_EQ(fresh.apply(normal, want).status, Status::kOk);
  for (std::size_t h = 0; h < hostile.size(); ++h) {
    StatisticalOutlierRemoval sor;
    sor.apply(hostile[h], got);  // any status; it must not poison the next frame
    ASSERT_EQ(sor.apply(normal, got).status, Status::kOk) << "after hostile frame " << h;
    EXPECT_EQ(got, want) << "after hostile frame " << h;
    for (std::size_t i = 0; i < normal.size(); ++i)
      ASSERT_NEAR(sor.mean_distances()[i], fresh.mean_distances()[i], 1e-7) << "after hostile frame " << h;
  }
}
