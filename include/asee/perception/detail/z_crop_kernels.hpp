// SPDX-License-Identifier: MIT
// Kernels of the z-range crop (ZCrop): over points [0, n) of float coordinates, the indices of
// the points whose x and y are finite and whose z lies in [lo, hi], written in input order to
// out. z_crop_plain is the reference; the SSE2 and AVX2 kernels give the same indices. Every
// kernel returns the kept count and sets i to the points it did (the caller finishes [i, n)
// with z_kept); a vector kernel may store up to eight indices past the kept count.
#pragma once

#include "asee/core/simd.hpp"
#include "asee/points/traits.hpp"

#include <cstddef>
#include <cstdint>

namespace asee::detail {

/// The crop's test for one point. NaN z fails both comparisons; x and y must be finite too:
/// x * 0 is +-0 for finite x and NaN otherwise, so adding it leaves a kept z unchanged and makes
/// a bad point fail (one range test instead of four).
ASEE_INLINE bool z_kept(float x, float y, float z, float lo, float hi) {
  const float zz = z + (x * 0.0f + y * 0.0f);
  return (zz >= lo) & (zz <= hi);
}

/// Reference: one point at a time (stride >= 3).
inline std::size_t z_crop_plain(const FloatXyz& xyz, std::size_t n, float lo, float hi, std::uint32_t* out,
                                std::size_t& i) {
  std::size_t m = 0;
  for (i = 0; i < n; ++i) {
    const float* p = xyz.data + i * xyz.stride;
    out[m] = static_cast<std::uint32_t>(i);
    m += z_kept(p[0], p[1], p[2], lo, hi);
  }
  return m;
}

#ifdef ASEE_SSE2
/// Four points at a time (stride >= 3): transpose to x, y, z lanes, the same test as the plain
/// loop, then the kept indices packed with a 16-entry table. Stops early enough that reading
/// four floats at the last point of a group stays inside the cloud.
inline std::size_t z_crop_sse2(const FloatXyz& xyz, std::size_t n, float lo, float hi, std::uint32_t* out,
                               std::size_t& i) {
  alignas(16) static constexpr std::uint32_t kPack[16][4] = {
      {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0}, {1, 2, 0, 0},
      {0, 1, 2, 0}, {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0}, {2, 3, 0, 0}, {0, 2, 3, 0},
      {1, 2, 3, 0}, {0, 1, 2, 3}};
  const float* d = xyz.data;
  const std::size_t st = xyz.stride;
  const __m128 vlo = _mm_set1_ps(lo), vhi = _mm_set1_ps(hi), zero = _mm_setzero_ps();
  std::size_t m = 0;
  for (i = 0; i + 4 < n; i += 4) {  // point i + 3 < n - 1: its 4-float load ends inside the cloud
    __m128 x, y, z0;
    load_xyz4_strided(d + i * st, st, x, y, z0);
    const __m128 z = _mm_add_ps(z0, _mm_add_ps(_mm_mul_ps(x, zero), _mm_mul_ps(y, zero)));
    const int mask = _mm_movemask_ps(_mm_and_ps(_mm_cmpge_ps(z, vlo), _mm_cmple_ps(z, vhi)));
    const __m128i idx = _mm_add_epi32(_mm_set1_epi32(static_cast<int>(i)),
                                      _mm_load_si128(reinterpret_cast<const __m128i*>(kPack[mask])));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + m), idx);
    m += static_cast<std::size_t>((0x4332322132212110ull >> (4 * mask)) & 0xf);  // popcount of mask
  }
  return m;
}
#endif

#ifdef ASEE_AVX2_DISPATCH
// Packing table for the AVX2 crop: lane l holds point kZCropLanePoint[l]; for an 8-bit lane
// mask, the set lanes ordered by their point (then don't-care lanes), so packed indices ascend.
inline constexpr int kZCropLanePoint[8] = {0, 2, 4, 6, 1, 3, 5, 7};
struct ZCropPack8 {
  alignas(32) std::int32_t lane[256][8];
  constexpr ZCropPack8() : lane{} {
    for (int m = 0; m < 256; ++m) {
      int k = 0;
      for (int point = 0; point < 8; ++point) {
        const int l = point % 2 == 0 ? point / 2 : 4 + point / 2;  // the lane holding this point
        if (m & (1 << l)) lane[m][k++] = l;
      }
    }
  }
};

/// Eight points of stride 4 (PCL's layout) per step: two points per 256-bit load, unpacked to
/// x, y, z lanes in the point order 0 2 4 6 | 1 3 5 7, the same test as the plain loop, and the
/// kept points' indices packed in ascending order with the table. Needs xyz.stride == 4.
ASEE_TARGET_AVX2 inline std::size_t z_crop_avx2_stride4(const FloatXyz& xyz, std::size_t n, float lo, float hi,
                                                        std::uint32_t* out, std::size_t& i) {
  static constexpr ZCropPack8 kPack8{};
  const float* d = xyz.data;
  const __m256 vlo = _mm256_set1_ps(lo), vhi = _mm256_set1_ps(hi), zero = _mm256_setzero_ps();
  const __m256i points =
      _mm256_setr_epi32(kZCropLanePoint[0], kZCropLanePoint[1], kZCropLanePoint[2], kZCropLanePoint[3],
                        kZCropLanePoint[4], kZCropLanePoint[5], kZCropLanePoint[6], kZCropLanePoint[7]);
  std::size_t m = 0;
  for (i = 0; i + 8 <= n; i += 8) {
    const float* p = d + i * 4;
    const __m256 a = _mm256_loadu_ps(p), b = _mm256_loadu_ps(p + 8);
    const __m256 c = _mm256_loadu_ps(p + 16), e = _mm256_loadu_ps(p + 24);
    const __m256 t0 = _mm256_unpacklo_ps(a, b), t1 = _mm256_unpackhi_ps(a, b);  // x0 x2 y0 y2 | x1 x3 y1 y3
    const __m256 t2 = _mm256_unpacklo_ps(c, e), t3 = _mm256_unpackhi_ps(c, e);  // z0 z2 w0 w2 | ...
    const __m256 x = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));       // x0 x2 x4 x6 | x1 x3 x5 x7
    const __m256 y = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    const __m256 z0 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    const __m256 z = _mm256_add_ps(z0, _mm256_add_ps(_mm256_mul_ps(x, zero), _mm256_mul_ps(y, zero)));
    const int mask =
        _mm256_movemask_ps(_mm256_and_ps(_mm256_cmp_ps(z, vlo, _CMP_GE_OQ), _mm256_cmp_ps(z, vhi, _CMP_LE_OQ)));
    const __m256i sel = _mm256_load_si256(reinterpret_cast<const __m256i*>(kPack8.lane[mask]));
    const __m256i idx =
        _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(i)), _mm256_permutevar8x32_epi32(points, sel));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m), idx);
    m += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
  }
  return m;
}
#endif

/// The fastest kernel this build and CPU have (xyz.data non-null, stride >= 3).
inline std::size_t z_crop(const FloatXyz& xyz, std::size_t n, float lo, float hi, std::uint32_t* out,
                          std::size_t& i) {
#ifdef ASEE_AVX2_DISPATCH
  if (xyz.stride == 4 && cpu_has_avx2()) return z_crop_avx2_stride4(xyz, n, lo, hi, out, i);
#endif
#ifdef ASEE_SSE2
  return z_crop_sse2(xyz, n, lo, hi, out, i);
#else
  return z_crop_plain(xyz, n, lo, hi, out, i);
#endif
}

}  // namespace asee::detail
