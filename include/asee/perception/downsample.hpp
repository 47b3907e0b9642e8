// SPDX-License-Identifier: MIT
// Stage c: downsample to at most N points per camera (the paper, Sec. II-C: 35000).
// Stratified random sampling: the n input indices are cut into N strata whose widths are n/N
// rounded down or up, and one index is drawn uniformly from each, so every point is kept with
// probability 1/width, within a point of N/n (pcl::RandomSample: N/n exactly, but unstratified).
// Exactly min(N, n) points come out, in input order, as a deterministic function of (seed, n).
// Cost is O(N), independent of n.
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
      // Stratum i is [floor(i n / N), floor((i + 1) n / N)), stepped in integers (Bresenham);
      // its width w is n / N or one more, and the pick is lo + floor(u w) for a 32-bit uniform u
      // (multiply-shift; bias below w / 2^32).
      const std::uint64_t q = n / N, rem = n % N;
      std::uint64_t lo = 0, acc = 0, bits = 0;
      const std::uint32_t* src = in.data();
      std::uint32_t* dst = out.data();
      for (std::size_t i = 0; i < N; ++i) {
        acc += rem;
        const std::uint64_t carry = acc >= N ? 1 : 0;
        acc -= carry * N;
        const std::uint64_t w = q + carry;
        if ((i & 1) == 0) bits = rng.next();  // two 32-bit draws per call
        const std::uint64_t u = (i & 1) == 0 ? (bits & 0xffffffffull) : (bits >> 32);
        dst[i] = src[lo + ((u * w) >> 32)];
        lo += w;
      }
    }
    r.points_out = out.size();
    r.status = out.empty() ? Status::kEmptyInput : Status::kOk;
    return r;
  }
};

}  // namespace asee
