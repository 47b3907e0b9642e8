// SPDX-License-Identifier: MIT
// Stage c: downsample to at most N points per camera (the paper, Sec. II-C: 35000).
// Stratified random sampling: the n input indices are cut into N equal strata and one index is
// drawn uniformly from each, so every point is kept with probability N/n (as with
// pcl::RandomSample), exactly min(N, n) points come out, in input order, and the result is a
// deterministic function of (seed, n). Cost is O(N), independent of n.
#pragma once

#include "asee/core/stage_result.hpp"

#include <cstdint>
#include <vector>

namespace asee {

/// splitmix64: a small, well-mixed, seedable generator (no global state).
struct SplitMix64 {
  std::uint64_t state;
  explicit SplitMix64(std::uint64_t seed) : state(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
};

class Downsample {
 public:
  struct Settings {
    std::size_t max_points = 35000;  ///< points kept per camera [points]
    std::uint64_t seed = 0x5eed;     ///< sampling seed; equal seeds give equal selections
  } settings;

  /// Selects from `in` (e.g. ZCrop's indices) into `out` (capacity reused).
  StageResult apply(const std::vector<std::uint32_t>& in, std::vector<std::uint32_t>& out) const {
    out.clear();
    StageResult r;
    const std::size_t n = in.size();
    r.points_in = n;
    if (settings.max_points == 0) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    if (n <= settings.max_points) {
      out.assign(in.begin(), in.end());
    } else {
      const std::size_t N = settings.max_points;
      out.resize(N);
      SplitMix64 rng(settings.seed);
      const double stratum = static_cast<double>(n) / static_cast<double>(N);  // > 1
      for (std::size_t i = 0; i < N; ++i) {
        const std::size_t lo = static_cast<std::size_t>(static_cast<double>(i) * stratum);
        std::size_t hi = static_cast<std::size_t>(static_cast<double>(i + 1) * stratum);
        if (hi > n) hi = n;
        const std::size_t width = hi > lo ? hi - lo : 1;
        std::size_t pick = lo + static_cast<std::size_t>(rng.uniform() * static_cast<double>(width));
        if (pick >= hi) pick = hi - 1;
        out[i] = in[pick];
      }
    }
    r.points_out = out.size();
    r.status = out.empty() ? Status::kEmptyInput : Status::kOk;
    return r;
  }
};

}  // namespace asee
