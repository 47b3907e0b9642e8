// SPDX-License-Identifier: MIT
// Kernels of the k-nearest selection (KnnSelect), over m candidates in structure of arrays (m a
// multiple of eight, pads far away):
//  - knn_distances_*: the squared distances d to the query (mul and add, never fused, so every
//    kernel computes the same bits) into D, and for each of the kKnnThresholds thresholds t the
//    count of d <= t;
//  - knn_band_*: the sum of sqrt(d) over d <= lo (their count in na), and the values in (lo, hi]
//    copied to B in index order (their count in nb); the sum differs between kernels only by
//    float rounding (four, eight or sixteen lanes).
// The *_plain functions are the reference; knn_distances and knn_band pick the fastest kernel
// this build has and, for AVX2 and AVX-512F, the CPU runs (KnnIsa, asked once per selector).
#pragma once

#include "asee/core/simd.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace asee::detail {

/// Number of count thresholds per pass.
inline constexpr int kKnnThresholds = 7;

/// Reference distances and counts.
inline void knn_distances_plain(const float* X, const float* Y, const float* Z, std::size_t m, float qx, float qy,
                                float qz, const float* t, std::uint32_t* cnt, float* D) {
  for (int i = 0; i < kKnnThresholds; ++i) cnt[i] = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const float dx = X[j] - qx, dy = Y[j] - qy, dz = Z[j] - qz;
    const float d = (dx * dx + dy * dy) + dz * dz;
    D[j] = d;
    for (int i = 0; i < kKnnThresholds; ++i) cnt[i] += d <= t[i];
  }
}

/// Index of the lowest set bit (x != 0).
inline unsigned lowest_bit(std::uint64_t x) {
#if defined(__GNUC__) || defined(__clang__)
  return static_cast<unsigned>(__builtin_ctzll(x));
#else
  unsigned i = 0;
  while (!(x & 1u)) {
    x >>= 1;
    ++i;
  }
  return i;
#endif
}

/// Second half of the four-lane band kernels: B gathered from the bit words W (bit j: D[j] is in
/// the band; one loop exit per 64 candidates instead of a branch per four), and the sum of the
/// four lane sums acc.
inline double knn_gather_band(const float* D, std::size_t m, const std::uint64_t* W, const float* acc, float* B,
                              std::size_t& nb) {
  const std::size_t words = (m + 63) / 64;
  std::size_t k = 0;
  for (std::size_t w = 0; w < words; ++w) {
    for (std::uint64_t bits = W[w]; bits != 0; bits &= bits - 1) B[k++] = D[w * 64 + lowest_bit(bits)];
  }
  nb = k;
  return (static_cast<double>(acc[0]) + acc[1]) + (static_cast<double>(acc[2]) + acc[3]);
}

/// Reference band: lane sums in j % 4 like the four-lane kernel, W of (m + 63) / 64 words.
inline double knn_band_plain(const float* D, std::size_t m, float lo, float hi, std::uint64_t* W, float* B,
                             std::size_t& na, std::size_t& nb) {
  float acc[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  const std::size_t words = (m + 63) / 64;
  for (std::size_t w = 0; w < words; ++w) W[w] = 0;
  na = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const float d = D[j];
    const bool in_a = d <= lo;
    acc[j % 4] += in_a ? std::sqrt(d) : 0.0f;
    na += in_a;
    W[j / 64] |= static_cast<std::uint64_t>(!in_a && d <= hi) << (j % 64);
  }
  return knn_gather_band(D, m, W, acc, B, nb);
}

#ifdef ASEE_SSE2
inline std::uint32_t hsum_epi32(__m128i v) {
  alignas(16) std::uint32_t l[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(l), v);
  return l[0] + l[1] + l[2] + l[3];
}

/// Distances and counts four lanes wide.
inline void knn_distances_sse2(const float* X, const float* Y, const float* Z, std::size_t m, float qx, float qy,
                               float qz, const float* t, std::uint32_t* cnt, float* D) {
  constexpr int kT = kKnnThresholds;
  const __m128 vx = _mm_set1_ps(qx), vy = _mm_set1_ps(qy), vz = _mm_set1_ps(qz);
  __m128i c[kT];
  __m128 vt[kT];
  for (int i = 0; i < kT; ++i) {
    c[i] = _mm_setzero_si128();
    vt[i] = _mm_set1_ps(t[i]);
  }
  for (std::size_t j = 0; j < m; j += 4) {
    const __m128 dx = _mm_sub_ps(_mm_loadu_ps(X + j), vx);
    const __m128 dy = _mm_sub_ps(_mm_loadu_ps(Y + j), vy);
    const __m128 dz = _mm_sub_ps(_mm_loadu_ps(Z + j), vz);
    const __m128 d = _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    _mm_storeu_ps(D + j, d);
    for (int i = 0; i < kT; ++i) c[i] = _mm_sub_epi32(c[i], _mm_castps_si128(_mm_cmple_ps(d, vt[i])));
  }
  for (int i = 0; i < kT; ++i) cnt[i] = hsum_epi32(c[i]);
}

/// Band four lanes wide.
inline double knn_band_sse2(const float* D, std::size_t m, float lo, float hi, std::uint64_t* W, float* B,
                            std::size_t& na, std::size_t& nb) {
  float acc[4];
  const __m128 vlo = _mm_set1_ps(lo), vhi = _mm_set1_ps(hi);
  __m128 vacc = _mm_setzero_ps();
  __m128i vna = _mm_setzero_si128();
  std::uint64_t word = 0;  // kept in a register, stored once per 64 candidates
  for (std::size_t j = 0; j < m; j += 4) {
    const __m128 d = _mm_loadu_ps(D + j);
    const __m128 in_a = _mm_cmple_ps(d, vlo);
    vacc = _mm_add_ps(vacc, _mm_and_ps(in_a, _mm_sqrt_ps(d)));
    vna = _mm_sub_epi32(vna, _mm_castps_si128(in_a));
    word |= static_cast<std::uint64_t>(_mm_movemask_ps(_mm_andnot_ps(in_a, _mm_cmple_ps(d, vhi)))) << (j % 64);
    if (j % 64 == 60) {
      W[j / 64] = word;
      word = 0;
    }
  }
  if (m % 64 != 0) W[m / 64] = word;
  _mm_storeu_ps(acc, vacc);
  na = hsum_epi32(vna);
  return knn_gather_band(D, m, W, acc, B, nb);
}
#endif

#ifdef ASEE_AVX2_DISPATCH
/// Distances and counts eight lanes wide (only the kernels are compiled for AVX2, so nothing
/// else, Eigen included, changes).
ASEE_TARGET_AVX2 inline void knn_distances_avx2(const float* X, const float* Y, const float* Z, std::size_t m,
                                                float qx, float qy, float qz, const float* t, std::uint32_t* cnt,
                                                float* D) {
  constexpr int kT = kKnnThresholds;
  const __m256 vx = _mm256_set1_ps(qx), vy = _mm256_set1_ps(qy), vz = _mm256_set1_ps(qz);
  __m256i c[kT];
  __m256 vt[kT];
  for (int i = 0; i < kT; ++i) {
    c[i] = _mm256_setzero_si256();
    vt[i] = _mm256_set1_ps(t[i]);
  }
  for (std::size_t j = 0; j < m; j += 8) {
    const __m256 dx = _mm256_sub_ps(_mm256_loadu_ps(X + j), vx);
    const __m256 dy = _mm256_sub_ps(_mm256_loadu_ps(Y + j), vy);
    const __m256 dz = _mm256_sub_ps(_mm256_loadu_ps(Z + j), vz);
    // mul and add, not fma: the same squared distances as the SSE2 and plain paths.
    const __m256 d =
        _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), _mm256_mul_ps(dz, dz));
    _mm256_storeu_ps(D + j, d);
    for (int i = 0; i < kT; ++i)
      c[i] = _mm256_sub_epi32(c[i], _mm256_castps_si256(_mm256_cmp_ps(d, vt[i], _CMP_LE_OQ)));
  }
  for (int i = 0; i < kT; ++i) {
    alignas(32) std::uint32_t l[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(l), c[i]);
    cnt[i] = l[0] + l[1] + l[2] + l[3] + l[4] + l[5] + l[6] + l[7];
  }
}

/// First half of knn_band_avx2: the bit words, the four lane sums and na.
ASEE_TARGET_AVX2 inline void knn_band_mask_avx2(const float* D, std::size_t m, float lo, float hi, std::uint64_t* W,
                                                float* acc4, std::size_t& na) {
  const __m256 vlo = _mm256_set1_ps(lo), vhi = _mm256_set1_ps(hi);
  __m256 vacc = _mm256_setzero_ps();
  std::size_t count_a = 0;
  std::uint64_t word = 0;
  for (std::size_t j = 0; j < m; j += 8) {
    const __m256 d = _mm256_loadu_ps(D + j);
    const __m256 in_a = _mm256_cmp_ps(d, vlo, _CMP_LE_OQ);
    vacc = _mm256_add_ps(vacc, _mm256_and_ps(in_a, _mm256_sqrt_ps(d)));
    count_a += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(in_a))));
    const __m256 in_b = _mm256_andnot_ps(in_a, _mm256_cmp_ps(d, vhi, _CMP_LE_OQ));
    word |= static_cast<std::uint64_t>(_mm256_movemask_ps(in_b)) << (j % 64);
    if (j % 64 == 56) {
      W[j / 64] = word;
      word = 0;
    }
  }
  if (m % 64 != 0) W[m / 64] = word;
  alignas(32) float l[8];
  _mm256_store_ps(l, vacc);
  for (int i = 0; i < 4; ++i) acc4[i] = l[i] + l[i + 4];
  na = count_a;
}

/// Band eight lanes wide.
inline double knn_band_avx2(const float* D, std::size_t m, float lo, float hi, std::uint64_t* W, float* B,
                            std::size_t& na, std::size_t& nb) {
  float acc[4];
  knn_band_mask_avx2(D, m, lo, hi, W, acc, na);
  return knn_gather_band(D, m, W, acc, B, nb);
}
#endif

#ifdef ASEE_AVX512_DISPATCH
/// Distances and counts sixteen lanes wide; a last half register runs under a mask. The counts
/// go through mask registers and scalar popcounts (the vector units are the busy ones).
ASEE_TARGET_AVX512 inline void knn_distances_avx512(const float* X, const float* Y, const float* Z, std::size_t m,
                                                    float qx, float qy, float qz, const float* t,
                                                    std::uint32_t* cnt, float* D) {
  constexpr int kT = kKnnThresholds;
  const __m512 vx = _mm512_set1_ps(qx), vy = _mm512_set1_ps(qy), vz = _mm512_set1_ps(qz);
  __m512 vt[kT];
  std::uint32_t c[kT];
  for (int i = 0; i < kT; ++i) {
    vt[i] = _mm512_set1_ps(t[i]);
    c[i] = 0;
  }
  for (std::size_t j = 0; j < m; j += 16) {
    const __mmask16 live = j + 16 <= m ? __mmask16(0xffff) : __mmask16(0x00ff);
    const __m512 dx = _mm512_sub_ps(_mm512_maskz_loadu_ps(live, X + j), vx);
    const __m512 dy = _mm512_sub_ps(_mm512_maskz_loadu_ps(live, Y + j), vy);
    const __m512 dz = _mm512_sub_ps(_mm512_maskz_loadu_ps(live, Z + j), vz);
    // Explicitly rounded mul and add: AVX-512F has FMA, and a compiler may fuse plain ones,
    // which would change the squared distances the other paths compute.
    constexpr int kNear = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
    // (The zero-masked forms: GCC's unmasked ones read an undefined register and warn.)
    const __m512 d = _mm512_maskz_add_round_ps(
        live,
        _mm512_maskz_add_round_ps(live, _mm512_maskz_mul_round_ps(live, dx, dx, kNear),
                                  _mm512_maskz_mul_round_ps(live, dy, dy, kNear), kNear),
        _mm512_maskz_mul_round_ps(live, dz, dz, kNear), kNear);
    _mm512_mask_storeu_ps(D + j, live, d);
    for (int i = 0; i < kT; ++i)
      c[i] += static_cast<std::uint32_t>(
          __builtin_popcount(static_cast<unsigned>(_mm512_mask_cmp_ps_mask(live, d, vt[i], _CMP_LE_OQ))));
  }
  for (int i = 0; i < kT; ++i) cnt[i] = c[i];
}

/// Band sixteen lanes wide: B packed with a register compress (not a compress to memory, which
/// some CPUs run slowly), so it may store up to sixteen floats past nb; W is not used.
ASEE_TARGET_AVX512 inline double knn_band_avx512(const float* D, std::size_t m, float lo, float hi,
                                                 std::uint64_t* /*W*/, float* B, std::size_t& na, std::size_t& nb) {
  const __m512 vlo = _mm512_set1_ps(lo), vhi = _mm512_set1_ps(hi);
  __m512 vacc = _mm512_setzero_ps();
  std::size_t ca = 0, cb = 0;
  for (std::size_t j = 0; j < m; j += 16) {
    const __mmask16 live = j + 16 <= m ? __mmask16(0xffff) : __mmask16(0x00ff);
    const __m512 d = _mm512_maskz_loadu_ps(live, D + j);
    const __mmask16 in_a = _mm512_mask_cmp_ps_mask(live, d, vlo, _CMP_LE_OQ);
    const __mmask16 in_b = _mm512_kandn(in_a, _mm512_mask_cmp_ps_mask(live, d, vhi, _CMP_LE_OQ));
    vacc = _mm512_add_ps(vacc, _mm512_maskz_sqrt_ps(in_a, d));
    ca += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(in_a)));
    _mm512_storeu_ps(B + cb, _mm512_maskz_compress_ps(in_b, d));
    cb += static_cast<std::size_t>(__builtin_popcount(static_cast<unsigned>(in_b)));
  }
  na = ca;
  nb = cb;
  alignas(64) float l[16];
  _mm512_store_ps(l, vacc);
  double sum = 0.0;
  for (int i = 0; i < 4; ++i)
    sum += (static_cast<double>(l[i]) + l[i + 4]) + (static_cast<double>(l[i + 8]) + l[i + 12]);
  return sum;
}
#endif

/// Which run-time-chosen kernels this CPU runs (asked once).
struct KnnIsa {
#ifdef ASEE_AVX2_DISPATCH
  bool avx2 = cpu_has_avx2();
#endif
#ifdef ASEE_AVX512_DISPATCH
  bool avx512 = cpu_has_avx512f();
#endif
};

/// The distances with the fastest kernel.
inline void knn_distances(const KnnIsa& isa, const float* X, const float* Y, const float* Z, std::size_t m, float qx,
                          float qy, float qz, const float* t, std::uint32_t* cnt, float* D) {
  (void)isa;
#ifdef ASEE_AVX512_DISPATCH
  if (isa.avx512) return knn_distances_avx512(X, Y, Z, m, qx, qy, qz, t, cnt, D);
#endif
#ifdef ASEE_AVX2_DISPATCH
  if (isa.avx2) return knn_distances_avx2(X, Y, Z, m, qx, qy, qz, t, cnt, D);
#endif
#ifdef ASEE_SSE2
  knn_distances_sse2(X, Y, Z, m, qx, qy, qz, t, cnt, D);
#else
  knn_distances_plain(X, Y, Z, m, qx, qy, qz, t, cnt, D);
#endif
}

/// The band with the fastest kernel (B needs 16 floats of slack past m, W (m + 63) / 64 words).
inline double knn_band(const KnnIsa& isa, const float* D, std::size_t m, float lo, float hi, std::uint64_t* W,
                       float* B, std::size_t& na, std::size_t& nb) {
  (void)isa;
#ifdef ASEE_AVX512_DISPATCH
  if (isa.avx512) return knn_band_avx512(D, m, lo, hi, W, B, na, nb);
#endif
#ifdef ASEE_AVX2_DISPATCH
  if (isa.avx2) return knn_band_avx2(D, m, lo, hi, W, B, na, nb);
#endif
#ifdef ASEE_SSE2
  return knn_band_sse2(D, m, lo, hi, W, B, na, nb);
#else
  return knn_band_plain(D, m, lo, hi, W, B, na, nb);
#endif
}

}  // namespace asee::detail
