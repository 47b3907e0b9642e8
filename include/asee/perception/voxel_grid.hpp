// SPDX-License-Identifier: MIT
// Stage f: voxel grid (the paper, Sec. II-C), one point per occupied voxel at the centroid of its
// points. Voxel membership, output order and centroids follow pcl::VoxelGrid: voxel (i, j, k) =
// floor(p * (1 / leaf)) in float arithmetic, voxels ordered by PCL's linear index
// i + j * nx + k * nx * ny (relative to the cloud's minimum voxel), centroid = float mean.
// Sorting is an LSD radix sort over preallocated buffers: O(n), no allocation in steady state.
#pragma once

#include "asee/core/stage_result.hpp"
#include "asee/points/traits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

namespace asee {

class VoxelGrid {
 public:
  struct Settings {
    float leaf = 0.004f;  ///< voxel edge [m]; the paper gives none, 4 mm is this library's choice
    std::size_t min_points_per_voxel = 1;  ///< voxels with fewer points are dropped [points]
  } settings;

  /// Non-finite input points are skipped. `out` capacity is reused.
  template <class Cloud>
  StageResult apply(const Cloud& cloud, std::vector<Eigen::Vector3f>& out) {
    out.clear();
    StageResult r;
    const std::size_t n = cloud_size(cloud);
    r.points_in = n;
    if (!(settings.leaf > 0.0f) || !std::isfinite(settings.leaf)) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    const float inv = 1.0f / settings.leaf;  // as pcl: inverse_leaf_size_ = 1 / leaf_size_ (float)
    // Pass 1: voxel coordinates of finite points and their bounds.
    cell_.resize(n);
    index_.resize(n);
    std::size_t m = 0;
    std::array<std::int64_t, 3> lo{std::numeric_limits<std::int64_t>::max(), std::numeric_limits<std::int64_t>::max(),
                                   std::numeric_limits<std::int64_t>::max()};
    std::array<std::int64_t, 3> hi{std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::min(),
                                   std::numeric_limits<std::int64_t>::min()};
    constexpr float kMaxCoord = 2.0e9f;  // |floor(p/leaf)| must fit in int32 like PCL's
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = cloud_point(cloud, i);
      if (!p.allFinite()) continue;
      const float fx = std::floor(p.x() * inv), fy = std::floor(p.y() * inv), fz = std::floor(p.z() * inv);
      if (!(std::fabs(fx) < kMaxCoord && std::fabs(fy) < kMaxCoord && std::fabs(fz) < kMaxCoord)) {
        r.status = Status::kInvalidArgument;  // coordinates too large for this leaf
        return r;
      }
      const std::array<std::int64_t, 3> c{static_cast<std::int64_t>(fx), static_cast<std::int64_t>(fy),
                                          static_cast<std::int64_t>(fz)};
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], c[a]);
        hi[a] = std::max(hi[a], c[a]);
      }
      cell_[m] = {c[0], c[1], c[2]};
      index_[m] = static_cast<std::uint32_t>(i);
      ++m;
    }
    if (m == 0) {
      r.status = Status::kEmptyInput;
      return r;
    }
    const std::uint64_t nx = static_cast<std::uint64_t>(hi[0] - lo[0] + 1);
    const std::uint64_t ny = static_cast<std::uint64_t>(hi[1] - lo[1] + 1);
    const std::uint64_t nz = static_cast<std::uint64_t>(hi[2] - lo[2] + 1);
    if (nx > (1ull << 21) || ny > (1ull << 21) || nz > (1ull << 21) || nx * ny > (1ull << 42) ||
        (nx * ny) * nz > (1ull << 62)) {
      r.status = Status::kInvalidArgument;  // leaf far too small for the extent
      return r;
    }
    // Pass 2: linear keys (PCL's order), then radix sort of (key, point) pairs.
    key_.resize(m);
    for (std::size_t j = 0; j < m; ++j) {
      key_[j] = static_cast<std::uint64_t>(cell_[j][0] - lo[0]) +
                static_cast<std::uint64_t>(cell_[j][1] - lo[1]) * nx +
                static_cast<std::uint64_t>(cell_[j][2] - lo[2]) * nx * ny;
    }
    const std::uint64_t max_key = nx * ny * nz - 1;
    radix_sort(m, max_key);
    // Pass 3: centroids of runs of equal keys.
    out.reserve(m);
    std::size_t j = 0;
    while (j < m) {
      std::size_t e = j + 1;
      while (e < m && key_[e] == key_[j]) ++e;
      if (e - j >= settings.min_points_per_voxel) {
        Eigen::Vector3f sum = Eigen::Vector3f::Zero();
        for (std::size_t q = j; q < e; ++q) sum += cloud_point(cloud, index_[q]);
        out.push_back(sum / static_cast<float>(e - j));
      }
      j = e;
    }
    r.points_out = out.size();
    r.status = out.empty() ? Status::kEmptyInput : Status::kOk;
    return r;
  }

  /// Pre-sizes the work buffers for clouds of up to n points.
  void reserve(std::size_t n) {
    cell_.reserve(n);
    index_.reserve(n);
    key_.reserve(n);
    key_tmp_.reserve(n);
    index_tmp_.reserve(n);
  }

 private:
  void radix_sort(std::size_t m, std::uint64_t max_key) {
    constexpr int kBits = 11;
    constexpr std::size_t kBuckets = std::size_t{1} << kBits;
    key_tmp_.resize(m);
    index_tmp_.resize(m);
    int bits = 0;
    while (bits < 64 && (max_key >> bits) != 0) bits += kBits;
    for (int shift = 0; shift < bits; shift += kBits) {
      std::array<std::uint32_t, kBuckets + 1> count{};
      for (std::size_t j = 0; j < m; ++j) ++count[((key_[j] >> shift) & (kBuckets - 1)) + 1];
      for (std::size_t b = 1; b <= kBuckets; ++b) count[b] += count[b - 1];
      for (std::size_t j = 0; j < m; ++j) {
        const std::uint32_t dst = count[(key_[j] >> shift) & (kBuckets - 1)]++;
        key_tmp_[dst] = key_[j];
        index_tmp_[dst] = index_[j];
      }
      key_.swap(key_tmp_);
      index_.swap(index_tmp_);
    }
  }

  std::vector<std::array<std::int64_t, 3>> cell_;
  std::vector<std::uint32_t> index_, index_tmp_;
  std::vector<std::uint64_t> key_, key_tmp_;
};

}  // namespace asee
