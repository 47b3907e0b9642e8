// SPDX-License-Identifier: MIT
// Shared helpers of the control tests: seeded RNG, case counts from ASEE_TEST_SEEDS.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <random>

#include <Eigen/Core>
#include <gtest/gtest.h>

namespace asee_test {

/// Number of random cases: ASEE_TEST_SEEDS if set (> 0), else `fallback`.
inline int seed_count(int fallback) {
  const char* e = std::getenv("ASEE_TEST_SEEDS");
  if (e) {
    const int n = std::atoi(e);
    if (n > 0) return n;
  }
  return fallback;
}

/// Fixed-seed generator for case `i` of a test (never clock-seeded).
inline std::mt19937_64 rng_for(std::uint64_t test_salt, int i) {
  return std::mt19937_64(0x5EEDA5EEULL ^ (test_salt * 0x9E3779B97F4A7C15ULL) ^ static_cast<std::uint64_t>(i));
}

/// Forbids Eigen's heap allocations for its lifetime (EIGEN_RUNTIME_NO_MALLOC, defined on every
/// translation unit of the control test binaries with NDEBUG removed, so Eigen asserts).
#ifdef EIGEN_RUNTIME_NO_MALLOC
struct NoMallocScope {
  NoMallocScope() { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoMallocScope() { Eigen::internal::set_is_malloc_allowed(true); }
};
#endif

using Scalars = ::testing::Types<float, double>;

/// Loose tolerance per scalar type: 1e-4 for float, 1e-10 for double.
template <class S>
constexpr S tight_tol() {
  return sizeof(S) == sizeof(float) ? S(1e-4) : S(1e-10);
}

}  // namespace asee_test
