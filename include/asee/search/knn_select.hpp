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
// The kernels and their plain reference: detail/knn_select_kernels.hpp.
#pragma once

#include "asee/search/detail/knn_select_kernels.hpp"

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
  static constexpr int kT = detail::kKnnThresholds;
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
    detail::knn_distances(isa_, X, Y, Z, m, qx, qy, qz, t, cnt, d2_.data());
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
    return detail::knn_band(isa_, d2_.data(), m, lo, hi, mask_.data(), band_.data(), na, nb_);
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

  detail::KnnIsa isa_;  // the kernels this CPU runs
  std::vector<float> d2_, band_;
  std::vector<std::uint64_t> mask_;
  std::size_t nb_ = 0;
};

}  // namespace asee
