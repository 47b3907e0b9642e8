// SPDX-License-Identifier: MIT
// KnnSelect: for one query and a block of candidate points (structure of arrays), the sum of the
// roots of the k smallest squared distances and the k-th squared distance, exactly.
// Pass 1 computes the squared distances and counts them below seven thresholds around a guess of
// the k-th value (the previous query's: neighbouring points have nearly equal k-th distances).
// Two thresholds that bracket the k-th value split the set into A (all among the k), a thin band
// B and the rest; pass 2 sums the roots over A and marks B, and only B (a handful of values) is
// ordered. A guess that brackets nothing is moved by the count ratio and the counts are redone
// on the stored distances. AVX-512F or AVX2 when the CPU has it (run-time check), else SSE2 (the
// x86-64 baseline), else plain code; all compute the same squared distances, so they select the
// same neighbours; the sums differ only by float rounding (in sixteen, eight or four lanes).
#pragma once

#include "asee/core/simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>


namespace asee {

class KnnSelect {
 public:
  /// Coordinate that pads a candidate block to a multiple of kLanes: its squared distance to any
  /// real point overflows to +inf, so a pad is never selected.
  static constexpr float kPad = 1.0e20f;
  static constexpr std::size_t kLanes = 8;  // padding unit: one AVX2 register, two SSE2 ones

  /// Candidates X, Y, Z [m] of length m_padded (a multiple of kLanes, pads = kPad), of which at
  /// least kq >= 1 are real. guess2 estimates the kq-th squared distance [m^2] (<= 0: none).
  /// Returns the sum over the kq smallest of sqrt(d2) [m] and writes the kq-th d2 to kth2 [m^2].
  double sum_roots(const float* X, const float* Y, const float* Z, std::size_t m_padded, float qx, float qy,
                   float qz, std::size_t kq, float guess2, float& kth2) {
    if (d2_.size() < m_padded) {
      d2_.resize(m_padded);
      band_.resize(m_padded + 16);  // + 16: slack of the AVX-512 band store
      mask_.resize(m_padded / 64 + 1);
    }
    float t[kT];
    std::uint32_t cnt[kT];
    const bool guessed = guess2 > 0.0f && std::isfinite(guess2);
    set_thresholds(guessed ? guess2 : -1.0f, t);
    distances(X, Y, Z, m_padded, qx, qy, qz, t, cnt);
    float lo = -1.0f, hi = std::numeric_limits<float>::max();
    bool ok = guessed && bracket(t, cnt, kq, lo, hi);
    for (int retry = 0; guessed && !ok && retry < 3; ++retry) {
      // Every threshold on one side: scale the guess by the count ratio (on a surface the count
      // inside r grows like r^2, so like d^2) and count again on the stored distances.
      const float g = cnt[0] >= kq ? t[0] * 0.9f * static_cast<float>(kq) / static_cast<float>(cnt[0])
                                   : t[kT - 1] * 1.1f * static_cast<float>(kq) / static_cast<float>(std::max(cnt[kT - 1], 1u));
      set_thresholds(g, t);
      count(m_padded, t, cnt);
      ok = bracket(t, cnt, kq, lo, hi);
    }
    if (!ok) {  // no bracket: B is everything (exact, just slower)
      lo = -1.0f;
      hi = std::numeric_limits<float>::max();
    }
    std::size_t na = 0;
    const double sum_a = sum_below_and_band(m_padded, lo, hi, na);
    return sum_a + smallest_of_band(kq - na, kth2);  // kq - na >= 1: count(d <= lo) < kq
  }

 private:
  static constexpr int kT = 7;
  // Thresholds on d^2 relative to the guess: the k-th distance within about -15 % .. +15 %,
  // finest near the guess (a thin band B).
  static constexpr float kFactor[kT] = {0.72f, 0.865f, 0.935f, 1.0f, 1.07f, 1.145f, 1.32f};

  static void set_thresholds(float g, float* t) {
    for (int i = 0; i < kT; ++i) t[i] = g * kFactor[i];
  }

  // lo = the largest threshold with count(d <= t) < kq, hi = the smallest with count >= kq.
  // The thresholds ascend (g > 0), so the counts do too: the bracket is at the number of
  // counts below kq (no branch on data that changes from point to point).
  static bool bracket(const float* t, const std::uint32_t* cnt, std::size_t kq, float& lo, float& hi) {
    int below = 0;
    for (int i = 0; i < kT; ++i) below += cnt[i] < kq ? 1 : 0;
    lo = below > 0 ? t[below - 1] : -1.0f;
    hi = below < kT ? t[below] : std::numeric_limits<float>::max();
    return below > 0 && below < kT;
  }

  void distances(const float* X, const float* Y, const float* Z, std::size_t m, float qx, float qy, float qz,
                 const float* t, std::uint32_t* cnt) {
    float* D = d2_.data();
#ifdef ASEE_AVX512_DISPATCH
    if (avx512_) return distances_avx512(X, Y, Z, m, qx, qy, qz, t, cnt);
#endif
#ifdef ASEE_AVX2_DISPATCH
    if (avx2_) return distances_avx2(X, Y, Z, m, qx, qy, qz, t, cnt);
#endif
#ifdef ASEE_SSE2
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
    for (int i = 0; i < kT; ++i) cnt[i] = hsum(c[i]);
#else
    for (int i = 0; i < kT; ++i) cnt[i] = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const float dx = X[j] - qx, dy = Y[j] - qy, dz = Z[j] - qz;
      const float d = (dx * dx + dy * dy) + dz * dz;
      D[j] = d;
      for (int i = 0; i < kT; ++i) cnt[i] += d <= t[i];
    }
#endif
  }

  void count(std::size_t m, const float* t, std::uint32_t* cnt) const {
    const float* D = d2_.data();
    for (int i = 0; i < kT; ++i) cnt[i] = 0;
    for (std::size_t j = 0; j < m; ++j) {
      for (int i = 0; i < kT; ++i) cnt[i] += D[j] <= t[i];
    }
  }

  // Sum of sqrt(d) over d <= lo (their count in na); the values in (lo, hi] go to band_ (nb_).
  double sum_below_and_band(std::size_t m, float lo, float hi, std::size_t& na) {
    const float* D = d2_.data();
    std::uint64_t* W = mask_.data();  // bit j: D[j] is in B
    float acc[4] = {0.0f, 0.0f, 0.0f, 0.0f};
    const std::size_t words = (m + 63) / 64;
#ifdef ASEE_AVX512_DISPATCH
    if (avx512_) return band_avx512(m, lo, hi, na);
#endif
#ifdef ASEE_AVX2_DISPATCH
    if (avx2_) {
      band_avx2(m, lo, hi, na, acc);
    } else
#endif
    {
#ifdef ASEE_SSE2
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
    na = hsum(vna);
#else
    for (std::size_t w = 0; w < words; ++w) W[w] = 0;
    na = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const float d = D[j];
      const bool in_a = d <= lo;
      acc[j % 4] += in_a ? std::sqrt(d) : 0.0f;
      na += in_a;
      W[j / 64] |= static_cast<std::uint64_t>(!in_a && d <= hi) << (j % 64);
    }
#endif
    }
    // Gather B from the bit words: one loop exit per 64 candidates instead of a branch per four.
    float* B = band_.data();
    std::size_t nb = 0;
    for (std::size_t w = 0; w < words; ++w) {
      for (std::uint64_t bits = W[w]; bits != 0; bits &= bits - 1) B[nb++] = D[w * 64 + lowest_bit(bits)];
    }
    nb_ = nb;
    return (static_cast<double>(acc[0]) + acc[1]) + (static_cast<double>(acc[2]) + acc[3]);
  }

  // Sum of sqrt over the `need` smallest of the band, and the need-th smallest in kth2.
  double smallest_of_band(std::size_t need, float& kth2) {
    float* B = band_.data();
    const std::size_t nb = nb_;
    float acc = 0.0f;
    if (nb <= 8) return sorted_prefix<8>(B, nb, need, kth2);
    if (nb <= 16) return sorted_prefix<16>(B, nb, need, kth2);
    std::nth_element(B, B + (need - 1), B + nb);
    kth2 = B[need - 1];
    for (std::size_t j = 0; j < need; ++j) acc += std::sqrt(B[j]);
    return static_cast<double>(acc);
  }

  // Bitonic sorting network over v[0..N), unrolled at compile time: stage K, step J.
  template <std::size_t N, std::size_t K, std::size_t J>
  static void bitonic(float* v) {
    if constexpr (K <= N) {
      for (std::size_t i = 0; i < N; ++i) {
        const std::size_t l = i ^ J;
        if (l > i) {
          const float mn = std::min(v[i], v[l]), mx = std::max(v[i], v[l]);
          const bool up = (i & K) == 0;
          v[i] = up ? mn : mx;
          v[l] = up ? mx : mn;
        }
      }
      if constexpr (J > 1) {
        bitonic<N, K, J / 2>(v);
      } else {
        bitonic<N, K * 2, K>(v);
      }
    }
  }

  // Sorts the band in a branch-free bitonic network of N (pads +inf), then sums the prefix.
  template <std::size_t N>
  static double sorted_prefix(const float* B, std::size_t nb, std::size_t need, float& kth2) {
    float v[N];
    for (std::size_t i = 0; i < N; ++i) v[i] = i < nb ? B[i] : std::numeric_limits<float>::infinity();
    bitonic<N, 2, 1>(v);
    kth2 = v[need - 1];
    float acc = 0.0f;
    for (std::size_t j = 0; j < need; ++j) acc += std::sqrt(v[j]);
    return static_cast<double>(acc);
  }

  static unsigned lowest_bit(std::uint64_t x) {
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

#ifdef ASEE_AVX2_DISPATCH
  // The same two passes eight lanes wide, for CPUs that have AVX2 (checked at run time; only
  // these two functions are compiled for it, so nothing else, Eigen included, changes).
  ASEE_TARGET_AVX2 void distances_avx2(const float* X, const float* Y, const float* Z, std::size_t m, float qx,
                                       float qy, float qz, const float* t, std::uint32_t* cnt) {
    float* D = d2_.data();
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

  ASEE_TARGET_AVX2 void band_avx2(std::size_t m, float lo, float hi, std::size_t& na, float* acc4) {
    const float* D = d2_.data();
    std::uint64_t* W = mask_.data();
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

  bool avx2_ = cpu_has_avx2();
#endif

#ifdef ASEE_AVX512_DISPATCH
  // The two passes sixteen lanes wide. m is a multiple of eight: a last half register runs
  // under a mask. The counts go through mask registers and scalar popcounts (the vector units
  // are the busy ones), and B is packed with a register compress (not a compress to memory,
  // which some CPUs run slowly).
  ASEE_TARGET_AVX512 void distances_avx512(const float* X, const float* Y, const float* Z, std::size_t m, float qx,
                                           float qy, float qz, const float* t, std::uint32_t* cnt) {
    float* D = d2_.data();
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

  ASEE_TARGET_AVX512 double band_avx512(std::size_t m, float lo, float hi, std::size_t& na) {
    const float* D = d2_.data();
    float* B = band_.data();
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
    nb_ = cb;
    alignas(64) float l[16];
    _mm512_store_ps(l, vacc);
    double sum = 0.0;
    for (int i = 0; i < 4; ++i) sum += (static_cast<double>(l[i]) + l[i + 4]) + (static_cast<double>(l[i + 8]) + l[i + 12]);
    return sum;
  }
  bool avx512_ = cpu_has_avx512f();
#endif

#ifdef ASEE_SSE2
  static std::uint32_t hsum(__m128i v) {
    alignas(16) std::uint32_t l[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(l), v);
    return l[0] + l[1] + l[2] + l[3];
  }
#endif

  std::vector<float> d2_, band_;
  std::vector<std::uint64_t> mask_;
  std::size_t nb_ = 0;
};

}  // namespace asee
