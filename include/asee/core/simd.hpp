// SPDX-License-Identifier: MIT
// SIMD selection: SSE2 is part of the x86-64 baseline, so it needs no compiler flag (asee never
// asks for -march=native or anything that would change Eigen's alignment). Kernels that use it
// keep a plain-code path with the same results for every other target.
#pragma once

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

// Small per-point helpers that must inline into their loops whatever the caller's size.
#if defined(__GNUC__) || defined(__clang__)
#define ASEE_INLINE inline __attribute__((always_inline))
#else
#define ASEE_INLINE inline
#endif
