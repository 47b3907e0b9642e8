// SPDX-License-Identifier: MIT
// Kernels of the voxel grid (VoxelGrid) over points [0, n) of float coordinates: the bounds
// (per-axis min and max, with the scalar rule that a NaN coordinate leaves a bound as it was)
// and the dense voxel keys (kVoxelNoKey for a non-finite point). The *_plain functions are the
// reference; the SSE2 kernels give the same bits. Every kernel returns the points it did (the
// caller finishes the rest with voxel_bounds_step / voxel_dense_key).
#pragma once

#include "asee/core/simd.hpp"
#include "asee/points/traits.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace asee::detail {

/// A non-finite point's dense key (dense keys are below 2^22).
inline constexpr std::uint32_t kVoxelNoKey = 0xffffffffu;

/// floor for |v| < 2^31 without a libm call (SSE2 has no rounding instruction): exact, since a
/// float of magnitude >= 2^24 is already an integer.
ASEE_INLINE int floor_int(float v) {
  const int i = static_cast<int>(v);
  return i - (v < static_cast<float>(i));
}

/// x * 0 is +-0 for finite x and NaN otherwise: one test for all three coordinates.
inline bool finite_xyz(const Eigen::Vector3f& p) { return p.x() * 0.0f + p.y() * 0.0f + p.z() * 0.0f == 0.0f; }

/// Linear voxel key of a point relative to the minimum voxel (lx, ly, lz) [1]:
/// i + j nx + k nx ny as PCL orders voxels.
struct VoxelKeyMap {
  float inv;
  int lx, ly, lz;
  std::uint64_t nx, ny;
  ASEE_INLINE std::uint64_t operator()(const Eigen::Vector3f& p) const {
    const auto kx = static_cast<std::uint64_t>(floor_int(p.x() * inv) - lx);
    const auto ky = static_cast<std::uint64_t>(floor_int(p.y() * inv) - ly);
    const auto kz = static_cast<std::uint64_t>(floor_int(p.z() * inv) - lz);
    return kx + (ky + kz * ny) * nx;
  }
};

/// One point into the bounds: branch-free min/max ("v < lo ? v : lo" passes NaN over).
ASEE_INLINE void voxel_bounds_step(const Eigen::Vector3f& p, float& lx, float& ly, float& lz, float& hx, float& hy,
                                   float& hz) {
  const float x = p.x(), y = p.y(), z = p.z();
  lx = x < lx ? x : lx;
  ly = y < ly ? y : ly;
  lz = z < lz ? z : lz;
  hx = x > hx ? x : hx;
  hy = y > hy ? y : hy;
  hz = z > hz ? z : hz;
}

/// One point's dense key (grids of up to 2^22 cells).
ASEE_INLINE std::uint32_t voxel_dense_key(const VoxelKeyMap& km, const Eigen::Vector3f& p) {
  return finite_xyz(p) ? static_cast<std::uint32_t>(km(p)) : kVoxelNoKey;
}

ASEE_INLINE Eigen::Vector3f xyz_point(const FloatXyz& f, std::size_t i) {
  const float* p = f.data + f.stride * i;
  return Eigen::Vector3f(p[0], p[1], p[2]);
}

/// Reference bounds: one point at a time.
inline std::size_t voxel_bounds_plain(const FloatXyz& f, std::size_t n, float& lx, float& ly, float& lz, float& hx,
                                      float& hy, float& hz) {
  for (std::size_t i = 0; i < n; ++i) voxel_bounds_step(xyz_point(f, i), lx, ly, lz, hx, hy, hz);
  return n;
}

/// Reference dense keys: one point at a time.
inline std::size_t voxel_dense_keys_plain(const FloatXyz& f, std::size_t n, const VoxelKeyMap& km, std::uint32_t* K) {
  for (std::size_t i = 0; i < n; ++i) K[i] = voxel_dense_key(km, xyz_point(f, i));
  return n;
}

#ifdef ASEE_SSE2
/// Points i..i+3 of the cloud's float coordinates as x, y, z lanes.
ASEE_INLINE void voxel_load4(const FloatXyz& f, std::size_t i, __m128& x, __m128& y, __m128& z) {
  if (f.stride == 3) {
    load_xyz4_packed(f.data + 3 * i, x, y, z);
  } else {
    load_xyz4_strided(f.data + f.stride * i, f.stride, x, y, z);
  }
}

/// Bounds four points at a time: min/max lanes with the scalar loop's NaN rule (minps keeps the
/// accumulator when the point's coordinate is NaN).
inline std::size_t voxel_bounds_sse2(const FloatXyz& f, std::size_t n, float& lx, float& ly, float& lz, float& hx,
                                     float& hy, float& hz) {
  __m128 vlx = _mm_set1_ps(lx), vly = _mm_set1_ps(ly), vlz = _mm_set1_ps(lz);
  __m128 vhx = _mm_set1_ps(hx), vhy = _mm_set1_ps(hy), vhz = _mm_set1_ps(hz);
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    __m128 x, y, z;
    voxel_load4(f, i, x, y, z);
    vlx = _mm_min_ps(x, vlx);
    vly = _mm_min_ps(y, vly);
    vlz = _mm_min_ps(z, vlz);
    vhx = _mm_max_ps(x, vhx);
    vhy = _mm_max_ps(y, vhy);
    vhz = _mm_max_ps(z, vhz);
  }
  alignas(16) float l[6][4];
  _mm_store_ps(l[0], vlx);
  _mm_store_ps(l[1], vly);
  _mm_store_ps(l[2], vlz);
  _mm_store_ps(l[3], vhx);
  _mm_store_ps(l[4], vhy);
  _mm_store_ps(l[5], vhz);
  for (int k = 0; k < 4; ++k) {
    lx = std::min(lx, l[0][k]);
    ly = std::min(ly, l[1][k]);
    lz = std::min(lz, l[2][k]);
    hx = std::max(hx, l[3][k]);
    hy = std::max(hy, l[4][k]);
    hz = std::max(hz, l[5][k]);
  }
  return i;
}

/// Dense keys four points at a time, in float: every term is an integer below 2^24 (cells <=
/// 2^22), so kx + (ky + kz ny) nx is exact and equals VoxelKeyMap's; floor(v) is
/// trunc(v) - (v < trunc(v)) as in floor_int.
inline std::size_t voxel_dense_keys_sse2(const FloatXyz& f, std::size_t n, const VoxelKeyMap& km, std::uint32_t* K) {
  const __m128 inv = _mm_set1_ps(km.inv), one = _mm_set1_ps(1.0f), zero = _mm_setzero_ps();
  const __m128 lx = _mm_set1_ps(static_cast<float>(km.lx)), ly = _mm_set1_ps(static_cast<float>(km.ly));
  const __m128 lz = _mm_set1_ps(static_cast<float>(km.lz));
  const __m128 nx = _mm_set1_ps(static_cast<float>(km.nx)), ny = _mm_set1_ps(static_cast<float>(km.ny));
  const auto floor4 = [one](__m128 v) {
    const __m128 t = _mm_cvtepi32_ps(_mm_cvttps_epi32(v));
    return _mm_sub_ps(t, _mm_and_ps(_mm_cmplt_ps(v, t), one));
  };
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    __m128 x, y, z;
    voxel_load4(f, i, x, y, z);
    const __m128 finite =
        _mm_cmpeq_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(x, zero), _mm_mul_ps(y, zero)), _mm_mul_ps(z, zero)), zero);
    const __m128 kx = _mm_sub_ps(floor4(_mm_mul_ps(x, inv)), lx);
    const __m128 ky = _mm_sub_ps(floor4(_mm_mul_ps(y, inv)), ly);
    const __m128 kz = _mm_sub_ps(floor4(_mm_mul_ps(z, inv)), lz);
    const __m128i key = _mm_cvttps_epi32(_mm_add_ps(kx, _mm_mul_ps(_mm_add_ps(ky, _mm_mul_ps(kz, ny)), nx)));
    const __m128i fin = _mm_castps_si128(finite);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(K + i),
                     _mm_or_si128(_mm_and_si128(fin, key), _mm_andnot_si128(fin, _mm_set1_epi32(-1))));
  }
  return i;
}
#endif

/// The bounds with the fastest kernel this build has (f.data non-null, stride >= 3).
inline std::size_t voxel_bounds(const FloatXyz& f, std::size_t n, float& lx, float& ly, float& lz, float& hx,
                                float& hy, float& hz) {
#ifdef ASEE_SSE2
  return voxel_bounds_sse2(f, n, lx, ly, lz, hx, hy, hz);
#else
  return voxel_bounds_plain(f, n, lx, ly, lz, hx, hy, hz);
#endif
}

/// The dense keys with the fastest kernel this build has (f.data non-null, stride >= 3).
inline std::size_t voxel_dense_keys(const FloatXyz& f, std::size_t n, const VoxelKeyMap& km, std::uint32_t* K) {
#ifdef ASEE_SSE2
  return voxel_dense_keys_sse2(f, n, km, K);
#else
  return voxel_dense_keys_plain(f, n, km, K);
#endif
}

}  // namespace asee::detail
