// SPDX-License-Identifier: MIT
// SIMD selection: SSE2 is part of the x86-64 baseline, so it needs no compiler flag (asee never
// asks for -march=native or anything that would change Eigen's alignment). Kernels that use it
// keep a plain-code path with the same results for every other target.
#pragma once

#include <cstddef>

// Define ASEE_NO_SIMD to build the plain paths only (the tests do, to check they agree).
#if !defined(ASEE_NO_SIMD) && (defined(__SSE2__) || defined(_M_X64) || (defined(_M_IX86_FP) && _M_IX86_FP >= 2))
#include <emmintrin.h>
#define ASEE_SSE2 1
#endif

// AVX2 kernels compiled per function (target attribute) and chosen at run time with
// __builtin_cpu_supports: the rest of the build stays at the baseline.
#if defined(ASEE_SSE2) && (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__)) && \
    !defined(ASEE_NO_AVX2_DISPATCH)
#include <immintrin.h>
#define ASEE_AVX2_DISPATCH 1
#define ASEE_TARGET_AVX2 __attribute__((target("avx2")))
namespace asee {
/// True when this CPU runs AVX2 (asked once; every dispatching kernel shares the answer).
inline bool cpu_has_avx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
}  // namespace asee
#endif

// AVX-512F kernels the same way (the k-nearest selection only, where sixteen lanes and mask
// registers halve the instructions per candidate). ASEE_NO_AVX512_DISPATCH keeps them out, so
// the tests can run the AVX2 kernels on a machine that has both.
#if defined(ASEE_AVX2_DISPATCH) && !defined(ASEE_NO_AVX512_DISPATCH)
#define ASEE_AVX512_DISPATCH 1
#define ASEE_TARGET_AVX512 __attribute__((target("avx512f")))
namespace asee {
/// True when this CPU runs AVX-512F.
inline bool cpu_has_avx512f() {
  static const bool has = __builtin_cpu_supports("avx512f");
  return has;
}
}  // namespace asee
#endif

#ifdef ASEE_SSE2
namespace asee {
/// Points i..i+3 of packed xyz floats (12 floats: x y z x | y z x y | z x y z) as x, y, z lanes.
inline void load_xyz4_packed(const float* p, __m128& x, __m128& y, __m128& z) {
  const __m128 a = _mm_loadu_ps(p), b = _mm_loadu_ps(p + 4), c = _mm_loadu_ps(p + 8);
  x = _mm_shuffle_ps(a, _mm_shuffle_ps(b, c, _MM_SHUFFLE(1, 1, 2, 2)), _MM_SHUFFLE(2, 0, 3, 0));
  y = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(0, 0, 1, 1)), _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 2, 3, 3)),
                     _MM_SHUFFLE(2, 0, 2, 0));
  z = _mm_shuffle_ps(_mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 1, 2, 2)), _mm_shuffle_ps(c, c, _MM_SHUFFLE(3, 3, 0, 0)),
                     _MM_SHUFFLE(2, 0, 2, 0));
}
/// Four points `stride` >= 3 floats apart as x, y, z lanes (one four-float load each, transposed:
/// the last point's load reads one float past its z, which must lie inside the caller's buffer).
inline void load_xyz4_strided(const float* p, std::size_t stride, __m128& x, __m128& y, __m128& z) {
  __m128 a = _mm_loadu_ps(p), b = _mm_loadu_ps(p + stride), c = _mm_loadu_ps(p + 2 * stride),
         d = _mm_loadu_ps(p + 3 * stride);
  _MM_TRANSPOSE4_PS(a, b, c, d);
  x = a;
  y = b;
  z = c;
}
}  // namespace asee
#endif

namespace asee {
/// Asks for the cache line at p ahead of use (a hint: never faults, no effect where unsupported).
inline void prefetch(const void* p) {
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(p);
#else
  (void)p;
#endif
}
}  // namespace asee

// Small per-point helpers that must inline into their loops whatever the caller's size.
#if defined(__GNUC__) || defined(__clang__)
#define ASEE_INLINE inline __attribute__((always_inline))
#else
#define ASEE_INLINE inline
#endif
