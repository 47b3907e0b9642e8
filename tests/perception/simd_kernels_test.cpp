// SPDX-License-Identifier: MIT
// Each SIMD kernel of the detail/ headers called directly against its plain reference (the
// stage tests reach only the kernel the CPU's best path picks). Built with the other SIMD path
// tests, so the plain build checks the dispatchers against the references.
#include <asee/perception/detail/probe_exclusion_kernels.hpp>
#include <asee/perception/detail/voxel_grid_kernels.hpp>
#include <asee/perception/detail/z_crop_kernels.hpp>
#include <asee/search/detail/knn_select_kernels.hpp>
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

using namespace asee;

namespace simd_kernels_test {

template <class F>
struct Kernel {
  std::string name;
  F* fn;
};

const float kBad[] = {NAN, INFINITY, -INFINITY};

// Random floats of n points, stride st (one spare float: the strided loads' over-read), with
// a non-finite coordinate in about one point in four, in every position.
std::vector<float> random_xyz(std::mt19937_64& rng, std::size_t n, std::size_t st, float a, float b) {
  std::uniform_real_distribution<float> u(a, b);
  std::vector<float> v(n * st + 1, 7.0f);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t c = 0; c < 3; ++c) v[i * st + c] = u(rng);
    const auto r = rng() % 12;
    if (r < 3) v[i * st + r] = kBad[rng() % 3];
  }
  return v;
}

using ZCropFn = std::size_t(const FloatXyz&, std::size_t, float, float, std::uint32_t*, std::size_t&);

std::vector<Kernel<ZCropFn>> z_crop_kernels(std::size_t stride) {
  std::vector<Kernel<ZCropFn>> k{{"dispatch", &detail::z_crop}};
#ifdef ASEE_SSE2
  k.push_back({"sse2", &detail::z_crop_sse2});
#endif
#ifdef ASEE_AVX2_DISPATCH
  if (stride == 4 && cpu_has_avx2()) k.push_back({"avx2", &detail::z_crop_avx2_stride4});
#endif
  (void)stride;
  return k;
}

}  // namespace simd_kernels_test

using namespace simd_kernels_test;

TEST(SimdKernels, ZCropKernelsMatchThePlainReference) {
  std::mt19937_64 rng(41);
  const float lo = 0.02f, hi = 0.25f;
  for (std::size_t st : {3u, 4u, 5u}) {
    for (std::size_t n : {0u, 1u, 4u, 5u, 8u, 9u, 17u, 1003u}) {
      std::vector<float> v = random_xyz(rng, n, st, -0.1f, 0.3f);
      for (std::size_t i = 0; i < n; i += 7) v[i * st + 2] = hi;  // bounds are inclusive
      const FloatXyz xyz{v.data(), st};
      std::vector<std::uint32_t> ref(n + 8);
      std::size_t i_ref = 0;
      ref.resize(detail::z_crop_plain(xyz, n, lo, hi, ref.data(), i_ref));
      ASSERT_EQ(i_ref, n);
      for (const auto& k : z_crop_kernels(st)) {
        std::vector<std::uint32_t> got(n + 8);
        std::size_t i = 0;
        std::size_t m = k.fn(xyz, n, lo, hi, got.data(), i);
        ASSERT_LE(i, n) << k.name;
        for (; i < n; ++i) {
          const float* p = v.data() + i * st;
          got[m] = static_cast<std::uint32_t>(i);
          m += detail::z_kept(p[0], p[1], p[2], lo, hi);
        }
        got.resize(m);
        EXPECT_EQ(got, ref) << k.name << " stride " << st << " n " << n;
      }
    }
  }
}

TEST(SimdKernels, VoxelKernelsMatchThePlainReference) {
  std::mt19937_64 rng(43);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  const float inv = 1.0f / 0.004f;
  for (std::size_t st : {3u, 4u, 6u}) {
    for (std::size_t n : {1u, 3u, 4u, 7u, 64u, 1001u}) {
      const std::vector<float> v = random_xyz(rng, n, st, -0.03f, 0.03f);
      const FloatXyz f{v.data(), st};
      float ref[6] = {kInf, kInf, kInf, -kInf, -kInf, -kInf};
      ASSERT_EQ(detail::voxel_bounds_plain(f, n, ref[0], ref[1], ref[2], ref[3], ref[4], ref[5]), n);
      // Keys relative to a grid over the cube that holds every finite coordinate.
      const int l = detail::floor_int(-0.03f * inv), h = detail::floor_int(0.03f * inv);
      const auto side = static_cast<std::uint64_t>(h - l + 1);
      const detail::VoxelKeyMap km{inv, l, l, l, side, side};
      std::vector<std::uint32_t> kref(n);
      ASSERT_EQ(detail::voxel_dense_keys_plain(f, n, km, kref.data()), n);
      struct {
        const char* name;
        std::size_t (*bounds)(const FloatXyz&, std::size_t, float&, float&, float&, float&, float&, float&);
        std::size_t (*keys)(const FloatXyz&, std::size_t, const detail::VoxelKeyMap&, std::uint32_t*);
      } kernels[] = {
          {"dispatch", &detail::voxel_bounds, &detail::voxel_dense_keys},
#ifdef ASEE_SSE2
          {"sse2", &detail::voxel_bounds_sse2, &detail::voxel_dense_keys_sse2},
#endif
      };
      for (const auto& k : kernels) {
        float b[6] = {kInf, kInf, kInf, -kInf, -kInf, -kInf};
        const std::size_t done = k.bounds(f, n, b[0], b[1], b[2], b[3], b[4], b[5]);
        ASSERT_LE(done, n);
        for (std::size_t i = done; i < n; ++i)
          detail::voxel_bounds_step(detail::xyz_point(f, i), b[0], b[1], b[2], b[3], b[4], b[5]);
        for (int c = 0; c < 6; ++c) EXPECT_EQ(b[c], ref[c]) << k.name << " bound " << c << " n " << n;
        std::vector<std::uint32_t> keys(n);
        const std::size_t kdone = k.keys(f, n, km, keys.data());
        ASSERT_LE(kdone, n);
        for (std::size_t i = kdone; i < n; ++i) keys[i] = detail::voxel_dense_key(km, detail::xyz_point(f, i));
        EXPECT_EQ(keys, kref) << k.name << " stride " << st << " n " << n;
      }
    }
  }
}

TEST(SimdKernels, ProbeExclusionKernelsMatchThePlainReference) {
  std::mt19937_64 rng(47);
  std::uniform_real_distribution<float> u(-0.06f, 0.06f);
  for (std::size_t n : {0u, 1u, 4u, 5u, 11u, 2001u}) {
    for (const float keep : {INFINITY, 0.04f}) {
      const Eigen::Matrix3f R =
          Eigen::AngleAxisf(0.3f, Eigen::Vector3f(1.0f, 2.0f, 3.0f).normalized()).toRotationMatrix();
      const detail::ProbeCrop box{R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2),
                                  0.001f,  -0.002f, 0.003f,  -0.02f,  -0.01f,  -0.05f,  0.02f,   0.01f,   0.001f,
                                  keep,    keep};
      std::vector<Eigen::Vector3f> pts(n);
      std::vector<std::uint8_t> cam(n);
      for (std::size_t i = 0; i < n; ++i) {
        pts[i] = Eigen::Vector3f(u(rng), u(rng), u(rng));
        // Runs of points kept in place (the kernel's no-move shortcut) and non-finite ones.
        if (i % 64 < 16) pts[i].z() = 0.2f;
        if (rng() % 16 == 0) pts[i][static_cast<int>(rng() % 3)] = kBad[rng() % 3];
        cam[i] = static_cast<std::uint8_t>(i % 2);
      }
      std::vector<Eigen::Vector3f> ref_p = pts;
      std::vector<std::uint8_t> ref_c = cam;
      std::size_t i_ref = 0;
      const std::size_t m_ref = detail::probe_exclusion_plain(box, ref_p.data(), ref_c.data(), n, i_ref, 0);
      ASSERT_EQ(i_ref, n);
      using Fn = std::size_t(const detail::ProbeCrop&, Eigen::Vector3f*, std::uint8_t*, std::size_t, std::size_t&,
                             std::size_t);
      std::vector<Kernel<Fn>> kernels;
#ifdef ASEE_SSE2
      kernels.push_back({"sse2", &detail::probe_exclusion_sse2});
#endif
      std::vector<Eigen::Vector3f> p = pts;
      std::vector<std::uint8_t> c = cam;
      EXPECT_EQ(detail::probe_exclusion(box, p.data(), c.data(), n), m_ref) << "dispatch";
      for (const auto& k : kernels) {
        p = pts;
        c = cam;
        std::size_t i = 0;
        std::size_t m = k.fn(box, p.data(), c.data(), n, i, 0);
        m = detail::probe_exclusion_plain(box, p.data(), c.data(), n, i, m);
        ASSERT_EQ(m, m_ref) << k.name << " n " << n;
        for (std::size_t j = 0; j < m; ++j) {
          // Bitwise, NaN included.
          EXPECT_EQ(std::memcmp(p[j].data(), ref_p[j].data(), sizeof(Eigen::Vector3f)), 0) << k.name << " " << j;
          EXPECT_EQ(c[j], ref_c[j]) << k.name << " " << j;
        }
      }
    }
  }
}

TEST(SimdKernels, KnnKernelsMatchThePlainReference) {
  using DistFn = void(const float*, const float*, const float*, std::size_t, float, float, float, const float*,
                      std::uint32_t*, float*);
  using BandFn = double(const float*, std::size_t, float, float, std::uint64_t*, float*, std::size_t&,
                        std::size_t&);
  struct Pair {
    std::string name;
    DistFn* dist;
    BandFn* band;
  };
  std::vector<Pair> kernels;
#ifdef ASEE_SSE2
  kernels.push_back({"sse2", &detail::knn_distances_sse2, &detail::knn_band_sse2});
#endif
#ifdef ASEE_AVX2_DISPATCH
  if (cpu_has_avx2()) kernels.push_back({"avx2", &detail::knn_distances_avx2, &detail::knn_band_avx2});
#endif
#ifdef ASEE_AVX512_DISPATCH
  if (cpu_has_avx512f()) kernels.push_back({"avx512", &detail::knn_distances_avx512, &detail::knn_band_avx512});
#endif
  std::mt19937_64 rng(53);
  std::uniform_real_distribution<float> u(-0.03f, 0.03f);
  constexpr int kT = detail::kKnnThresholds;
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t real = 1 + static_cast<std::size_t>(rng() % 300);
    const std::size_t m = (real + 7) / 8 * 8;
    std::vector<float> X(m, 1.0e20f), Y(m, 1.0e20f), Z(m, 1.0e20f);
    for (std::size_t j = 0; j < real; ++j) {
      X[j] = u(rng);
      Y[j] = u(rng);
      Z[j] = trial % 3 == 0 ? 0.0f : u(rng);
    }
    const float qx = X[0], qy = Y[0], qz = Z[0];
    float t[kT];
    for (int i = 0; i < kT; ++i) t[i] = 1e-4f * static_cast<float>(i + 1) * static_cast<float>(trial % 5);
    std::vector<float> d_ref(m);
    std::uint32_t c_ref[kT];
    detail::knn_distances_plain(X.data(), Y.data(), Z.data(), m, qx, qy, qz, t, c_ref, d_ref.data());
    std::vector<float> sorted(d_ref.begin(), d_ref.begin() + static_cast<std::ptrdiff_t>(real));
    std::sort(sorted.begin(), sorted.end());
    const float lo = trial % 4 == 0 ? -1.0f : sorted[real / 3], hi = sorted[std::min(real - 1, real / 3 + 9)];
    std::vector<std::uint64_t> w_ref(m / 64 + 1);
    std::vector<float> b_ref(m + 16);
    std::size_t na_ref = 0, nb_ref = 0;
    const double s_ref = detail::knn_band_plain(d_ref.data(), m, lo, hi, w_ref.data(), b_ref.data(), na_ref, nb_ref);
    for (const auto& k : kernels) {
      std::vector<float> d(m);
      std::uint32_t cnt[kT];
      k.dist(X.data(), Y.data(), Z.data(), m, qx, qy, qz, t, cnt, d.data());
      for (std::size_t j = 0; j < m; ++j) ASSERT_EQ(d[j], d_ref[j]) << k.name << " trial " << trial << " j " << j;
      for (int i = 0; i < kT; ++i) EXPECT_EQ(cnt[i], c_ref[i]) << k.name << " trial " << trial << " t " << i;
      std::vector<std::uint64_t> w(m / 64 + 1);
      std::vector<float> b(m + 16);
      std::size_t na = 0, nb = 0;
      const double s = k.band(d_ref.data(), m, lo, hi, w.data(), b.data(), na, nb);
      EXPECT_EQ(na, na_ref) << k.name << " trial " << trial;
      ASSERT_EQ(nb, nb_ref) << k.name << " trial " << trial;
      for (std::size_t j = 0; j < nb; ++j) EXPECT_EQ(b[j], b_ref[j]) << k.name << " trial " << trial;
      // Lane sums in another grouping: each root and addition rounds once in float.
      EXPECT_NEAR(s, s_ref, 4.0 * static_cast<double>(na + 1) * 0x1p-24 * s_ref + 1e-12) << k.name;
    }
  }
}
