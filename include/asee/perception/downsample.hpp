// SPDX-License-Identifier: MIT
// Stage c: downsample to at most N points per camera (the paper, Sec. II-C: 35000).
// Stratified random sampling: the n input indices are cut into N strata whose widths are n/N
// rounded down or up, and one index is drawn uniformly from each, so every point is kept with
// probability 1/width, within a point of N/n (pcl::RandomSample: N/n exactly, but unstratified).
// Exactly min(N, n) points come out, in input order, as a deterministic function of (seed, n).
// Cost is O(N), independent of n.
#pragma once

#include "asee/core/setting.hpp"
#include "asee/core/stage_result.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace asee {

/// splitmix64: a small, well-mixed, seedable generator (no global state).
struct SplitMix64 {
  std::uint64_t state;
  explicit SplitMix64(std::uint64_t seed) : state(seed) {}
  static constexpr std::uint64_t kGamma = 0x9e3779b97f4a7c15ull;
  std::uint64_t next() { return mix(state += kGamma); }
  /// The output for a given state (next() is mix(state += kGamma)): counter-based.
  static std::uint64_t mix(std::uint64_t z) {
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

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field).
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(SettingInfo{"downsample/max_points", "max-points", "points", "downsample: points kept per camera (paper)",
                  Range::closed(1, kMaxSettingCount)},
      self.settings.max_points);
    f(SettingInfo{"downsample/seed", "seed", "1", "downsample: sampling seed; equal seeds give equal selections",
                  Range::closed(0, 4294967295.0)},
      self.settings.seed);
  }

  /// Selects from `in` (e.g. ZCrop's indices) into `out` (capacity reused).
  StageResult apply(const std::vector<std::uint32_t>& in, std::vector<std::uint32_t>& out) const {
    StageResult r;
    const std::size_t n = in.size();
    r.points_in = n;
    if (settings.max_points == 0) {
      out.clear();
      r.status = Status::kInvalidArgument;
      return r;
    }
    if (n <= settings.max_points) {
      out.assign(in.begin(), in.end());
    } else {
      // Not cleared first: at a steady N the size is already right, and resize zero-fills nothing.
      out.resize(settings.max_points);
      pick(in.data(), n, settings.max_points, settings.seed, out.data());
    }
    r.points_out = out.size();
    r.status = out.empty() ? Status::kEmptyInput : Status::kOk;
    return r;
  }

 private:
  // Stratum i is [floor(i n / N), floor((i + 1) n / N)); its width w is n / N or one more, and
  // the pick is lo + floor(u w) for a 32-bit uniform u (multiply-shift; bias below w / 2^32).
  // Strata go in pairs, one SplitMix64 draw per pair (low half, then high half); the draw of
  // pair p is the generator's (p + 1)-th output, mix(seed + (p + 1) gamma), so it needs no state
  // carried from pair to pair. The N strata are split into kChains contiguous blocks stepped
  // together: four independent Bresenham chains instead of one long dependency chain, with the
  // same picks as stepping stratum by stratum.
  static void pick(const std::uint32_t* src, std::size_t n, std::size_t N, std::uint64_t seed, std::uint32_t* dst) {
    const std::uint64_t q = n / N, rem = n % N;
    constexpr std::size_t kChains = 4;
    const std::size_t pairs = (N + 1) / 2;
    const std::size_t per = (pairs + kChains - 1) / kChains;  // pairs per chain
    std::uint64_t lo[kChains], acc[kChains];
    std::size_t first[kChains], last[kChains];
    for (std::size_t c = 0; c < kChains; ++c) {
      first[c] = std::min(N, 2 * c * per);
      last[c] = std::min(N, 2 * (c + 1) * per);
      // After i strata: lo = i q + floor(i rem / N), acc = i rem mod N (no overflow: the indices
      // are 32-bit, so i < N < n <= 2^32 and rem < N).
      const std::uint64_t ir = static_cast<std::uint64_t>(first[c]) * rem;
      lo[c] = first[c] * q + ir / N;
      acc[c] = ir % N;
    }
    const auto step = [&](std::size_t c, std::size_t i, std::uint64_t u) {
      acc[c] += rem;
      const std::uint64_t carry = acc[c] >= N ? 1 : 0;
      acc[c] -= carry * N;
      const std::uint64_t w = q + carry;
      dst[i] = src[lo[c] + ((u * w) >> 32)];
      lo[c] += w;
    };
    const auto draw = [seed](std::size_t pair) { return SplitMix64::mix(seed + (pair + 1) * SplitMix64::kGamma); };
    for (std::size_t j = 0; j < per; ++j) {
      for (std::size_t c = 0; c < kChains; ++c) {
        const std::size_t i = first[c] + 2 * j;
        if (i >= last[c]) continue;
        const std::uint64_t bits = draw(i / 2);
        step(c, i, bits & 0xffffffffull);
        if (i + 1 < last[c]) step(c, i + 1, bits >> 32);
      }
    }
  }
};

}  // namespace asee
