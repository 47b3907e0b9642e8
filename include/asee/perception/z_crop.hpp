// SPDX-License-Identifier: MIT
// Stage b: z-range crop in each camera's own frame (the paper, Sec. II-C: [0.02, 0.25]; the paper
// writes "cm", but the D405's range is 7-50 cm, so metres are meant). Keeps finite points with
// z_min <= z <= z_max, as pcl::PassThrough on "z" does, and returns their indices.
#pragma once

#include "asee/core/simd.hpp"
#include "asee/core/stage_result.hpp"
#include "asee/points/traits.hpp"

#include <cmath>
#include <cstdint>

namespace asee {

class ZCrop {
 public:
  struct Settings {
    float z_min = 0.02f;  ///< nearest kept depth [m]
    float z_max = 0.25f;  ///< farthest kept depth [m]
  } settings;

  /// kept receives the indices of the kept points, in input order (capacity is reused).
  template <class Cloud>
  StageResult apply(const Cloud& cloud, std::vector<std::uint32_t>& kept) {
    kept.clear();
    StageResult r;
    const std::size_t n = cloud_size(cloud);
    r.points_in = n;
    if (!(settings.z_min <= settings.z_max) || !std::isfinite(settings.z_min) || !std::isfinite(settings.z_max)) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    if (n > 0xffffffffu) {
      r.status = Status::kCapacityExceeded;
      return r;
    }
    // Written into a scratch buffer that keeps its size (+8: slack of the SIMD store), then
    // copied out: resizing `kept` up to n each frame would zero-fill what the last frame left.
    if (scratch_.size() < n + 8) scratch_.resize(n + 8);
    std::uint32_t* out = scratch_.data();
    std::size_t m = 0, i = 0;
    const float lo = settings.z_min, hi = settings.z_max;
#ifdef ASEE_SSE2
    const FloatXyz xyz = cloud_xyz(cloud);
#ifdef ASEE_AVX2_DISPATCH
    if (xyz.data != nullptr && xyz.stride == 4 && avx2_) {
      m = crop_avx2_stride4(xyz.data, n, lo, hi, out, i);
    } else
#endif
    if (xyz.data != nullptr && xyz.stride >= 3) {
      m = crop_sse2(xyz, n, lo, hi, out, i);
    }
#endif
    for (; i < n; ++i) {
      const Eigen::Vector3f p = cloud_point(cloud, i);
      // NaN z fails both comparisons; x and y must be finite too: x * 0 is +-0 for finite x and
      // NaN otherwise, so adding it leaves a kept z unchanged and makes a bad point fail (one
      // range test instead of four).
      const float z = p.z() + (p.x() * 0.0f + p.y() * 0.0f);
      out[m] = static_cast<std::uint32_t>(i);
      m += (z >= lo) & (z <= hi);
    }
    kept.assign(scratch_.begin(), scratch_.begin() + static_cast<std::ptrdiff_t>(m));
    r.points_out = m;
    r.status = m > 0 ? Status::kOk : Status::kEmptyInput;
    return r;
  }

 private:
  std::vector<std::uint32_t> scratch_;

#ifdef ASEE_SSE2
  // Packing table for the AVX2 crop: lane l holds point kLanePoint[l]; for an 8-bit lane mask,
  // the set lanes ordered by their point (then don't-care lanes), so packed indices ascend.
  static constexpr int kLanePoint[8] = {0, 2, 4, 6, 1, 3, 5, 7};
  struct Pack8 {
    alignas(32) std::int32_t lane[256][8];
    constexpr Pack8() : lane{} {
      for (int m = 0; m < 256; ++m) {
        int k = 0;
        for (int point = 0; point < 8; ++point) {
          const int l = point % 2 == 0 ? point / 2 : 4 + point / 2;  // the lane holding this point
          if (m & (1 << l)) lane[m][k++] = l;
        }
      }
    }
  };

#ifdef ASEE_AVX2_DISPATCH
  // Eight points of stride 4 (PCL's layout) per step: two points per 256-bit load, unpacked to
  // x, y, z lanes in the point order 0 2 4 6 | 1 3 5 7, the same test as the plain loop, and the
  // kept points' indices packed in ascending order with the table.
  ASEE_TARGET_AVX2 static std::size_t crop_avx2_stride4(const float* d, std::size_t n, float lo, float hi,
                                                        std::uint32_t* out, std::size_t& i) {
    static constexpr Pack8 kPack8{};
    const __m256 vlo = _mm256_set1_ps(lo), vhi = _mm256_set1_ps(hi), zero = _mm256_setzero_ps();
    const __m256i points = _mm256_setr_epi32(kLanePoint[0], kLanePoint[1], kLanePoint[2], kLanePoint[3], kLanePoint[4],
                                             kLanePoint[5], kLanePoint[6], kLanePoint[7]);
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
      const int mask = _mm256_movemask_ps(
          _mm256_and_ps(_mm256_cmp_ps(z, vlo, _CMP_GE_OQ), _mm256_cmp_ps(z, vhi, _CMP_LE_OQ)));
      const __m256i sel = _mm256_load_si256(reinterpret_cast<const __m256i*>(kPack8.lane[mask]));
      const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(i)), _mm256_permutevar8x32_epi32(points, sel));
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + m), idx);
      m += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(mask)));
    }
    return m;
  }
  bool avx2_ = cpu_has_avx2();
#endif

  // Four points at a time: transpose to x, y, z lanes, the same test as the plain loop, then the
  // kept indices packed with a 16-entry table. Stops early enough that reading four floats at
  // the last point of a group stays inside the cloud; returns the kept count, sets i.
  static std::size_t crop_sse2(const FloatXyz& xyz, std::size_t n, float lo, float hi, std::uint32_t* out,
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
};

}  // namespace asee
