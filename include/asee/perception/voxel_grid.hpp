// SPDX-License-Identifier: MIT
// Stage f: voxel grid (the paper, Sec. II-C), one point per occupied voxel at the centroid of its
// points. Voxel membership, output order and centroids follow pcl::VoxelGrid: voxel (i, j, k) =
// floor(p * (1 / leaf)) in float arithmetic, voxels ordered by PCL's linear index
// i + j * nx + k * nx * ny (relative to the cloud's minimum voxel), centroid = float mean.
// Points are summed into their voxel through a dense key -> voxel table, and only the voxels are
// ordered (LSD radix sort over preallocated buffers); a grid too large for the table sorts the
// points instead. O(n), no allocation in steady state. Centroids are float sums like PCL's, in
// another order (they agree to float rounding, < 1e-6 m). The bounds and key kernels and their
// plain references: detail/voxel_grid_kernels.hpp.
// From a FusedCloud it also keeps, per voxel, each camera's count and the gap between the two
// cameras' means (cameras()), from which the tip fit takes out a cam1_T_cam2 calibration error.
#pragma once

#include "asee/core/setting.hpp"
#include "asee/core/stage_result.hpp"
#include "asee/perception/detail/voxel_grid_kernels.hpp"
#include "asee/points/fused_cloud.hpp"
#include "asee/points/traits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace asee {

class VoxelGrid {
 public:
  struct Settings {
    float leaf = 0.004f;  ///< voxel edge [m]; the paper gives none, 4 mm is this library's choice
    std::size_t min_points_per_voxel = 1;  ///< voxels with fewer points are dropped [points]
  } settings;

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field).
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(SettingInfo{"voxel_grid/leaf", "leaf", "m", "voxel grid: voxel edge (this library's choice; the paper gives none)",
                  Range::above(0, 1)},
      self.settings.leaf);
    f(SettingInfo{"voxel_grid/min_points_per_voxel", "min-points-per-voxel", "points",
                  "voxel grid: voxels with fewer points are dropped", Range::closed(1, kMaxSettingCount)},
      self.settings.min_points_per_voxel);
  }

  /// Non-finite input points are skipped. `out` capacity is reused.
  template <class Cloud>
  StageResult apply(const Cloud& cloud, std::vector<Eigen::Vector3f>& out) {
    out.clear();
    cameras_.clear();
    StageResult r;
    r.points_in = cloud_size(cloud);
    if (!(settings.leaf > 0.0f) || !std::isfinite(settings.leaf)) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    const float inv = 1.0f / settings.leaf;  // as pcl: inverse_leaf_size_ = 1 / leaf_size_ (float)
    Eigen::Array3f pmin, pmax;
    KeyMap key_of{};
    std::uint64_t cells = 0;
    r.status = bounds(cloud, pmin, pmax);
    if (r.status == Status::kOk) r.status = grid(pmin, pmax, inv, key_of, cells);
    if (r.status != Status::kOk) return r;
    const bool dense = cells <= kDenseCells;
    const std::size_t m = dense ? accumulate_dense(cloud, key_of, cells) : key_points(cloud, key_of);
    if (m == 0) {
      r.status = Status::kEmptyInput;  // finite bounds, but no point finite in all three
      return r;
    }
    radix_sort(m, cells - 1);
    centroids(cloud, m, dense, out);
    r.points_out = out.size();
    r.status = out.empty() ? Status::kEmptyInput : Status::kOk;
    return r;
  }

  /// Of the last output's voxels, each camera's points and the gap between them, parallel to
  /// the output; empty when the input was not a FusedCloud (no camera tags).
  const std::vector<VoxelCameras>& cameras() const { return cameras_; }

  /// Pre-sizes the work buffers for clouds of up to n points.
  void reserve(std::size_t n) {
    sum_.reserve(n);
    count_.reserve(n);
    cam2_.reserve(n);
    sum2_.reserve(n);
    cameras_.reserve(n);
    index_.reserve(n);
    key_.reserve(n);
    key_tmp_.reserve(n);
    index_tmp_.reserve(n);
    key32_.reserve(n);
  }

 private:
  using KeyMap = detail::VoxelKeyMap;  // linear voxel key relative to the minimum voxel
  template <class Cloud>
  static constexpr bool kTagged = std::is_same_v<Cloud, FusedCloud>;  // points carry their camera

  // Pass 1: bounds. floor(p * inv) is monotonic in p, so the voxel bounds are the voxels of the
  // bounds (PCL's min_b_, max_b_) and one range check covers every point. A larger box (the
  // finite coordinates of a partly NaN point) changes no output: the key order is the
  // lexicographic (k, j, i) order for any box that holds the points.
  // Branch-free min/max first ("v < lo ? v : lo" passes NaN over); an infinite coordinate
  // shows in the result, and only then are the bounds redone over the finite points.
  template <class Cloud>
  static Status bounds(const Cloud& cloud, Eigen::Array3f& pmin, Eigen::Array3f& pmax) {
    const std::size_t n = cloud_size(cloud);
    constexpr float kInf = std::numeric_limits<float>::infinity();
    float lx = kInf, ly = kInf, lz = kInf, hx = -kInf, hy = -kInf, hz = -kInf;  // scalars stay in registers
    std::size_t i0 = 0;
    const FloatXyz f = cloud_xyz(cloud);
    if (f.data != nullptr && f.stride >= 3) i0 = detail::voxel_bounds(f, n, lx, ly, lz, hx, hy, hz);
    for (std::size_t i = i0; i < n; ++i) detail::voxel_bounds_step(cloud_point(cloud, i), lx, ly, lz, hx, hy, hz);
    pmin = Eigen::Array3f(lx, ly, lz);
    pmax = Eigen::Array3f(hx, hy, hz);
    if (pmin.allFinite() && pmax.allFinite()) return Status::kOk;
    pmin.setConstant(kInf);
    pmax.setConstant(-kInf);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = cloud_point(cloud, i);
      if (!detail::finite_xyz(p)) continue;
      pmin = pmin.min(p.array());
      pmax = pmax.max(p.array());
    }
    return pmin.allFinite() && pmax.allFinite() ? Status::kOk : Status::kEmptyInput;  // else no finite point
  }

  // The grid over the bounds: the key map and the number of cells, or kInvalidArgument when the
  // coordinates or the cell count do not fit PCL's int32 voxel indices.
  static Status grid(const Eigen::Array3f& pmin, const Eigen::Array3f& pmax, float inv, KeyMap& key_of,
                     std::uint64_t& cells) {
    constexpr float kMaxCoord = 2.0e9f;  // |floor(p/leaf)| must fit in int32 like PCL's
    const Eigen::Array3f fmin = (pmin * inv).floor(), fmax = (pmax * inv).floor();
    if (!((fmin.abs() < kMaxCoord).all() && (fmax.abs() < kMaxCoord).all())) return Status::kInvalidArgument;
    const Eigen::Array3i lo = fmin.cast<int>();
    const std::uint64_t nx = static_cast<std::uint64_t>(static_cast<std::int64_t>(fmax.x()) - lo.x() + 1);
    const std::uint64_t ny = static_cast<std::uint64_t>(static_cast<std::int64_t>(fmax.y()) - lo.y() + 1);
    const std::uint64_t nz = static_cast<std::uint64_t>(static_cast<std::int64_t>(fmax.z()) - lo.z() + 1);
    if (nx > (1ull << 21) || ny > (1ull << 21) || nz > (1ull << 21) || nx * ny > (1ull << 42) ||
        (nx * ny) * nz > (1ull << 62)) {
      return Status::kInvalidArgument;  // leaf far too small for the extent
    }
    key_of = KeyMap{inv, lo.x(), lo.y(), lo.z(), nx, ny};
    cells = nx * ny * nz;
    return Status::kOk;
  }

  // Pass 2, grids of up to kDenseCells cells: linear keys (PCL's order, i + j nx + k nx ny), and
  // each point summed into its voxel through a dense key -> voxel table (reset after use, so it
  // costs nothing per frame beyond the voxels touched). Returns the voxels; key_ and index_ then
  // hold each voxel's key and accumulator.
  template <class Cloud>
  std::size_t accumulate_dense(const Cloud& cloud, const KeyMap& key_of, std::uint64_t cells) {
    const std::size_t n = cloud_size(cloud);
    if (slot_.size() < cells) slot_.resize(cells, kEmpty);  // grows with the extent only
    grow(key_, n);
    grow(sum_, n);
    grow(count_, n);
    if constexpr (kTagged<Cloud>) {
      grow(cam2_, n);
      grow(sum2_, n);
    }
    grow(key32_, n);
    // The keys first, four points at a time where the coordinates are floats in memory
    // (kNoKey marks a non-finite point), then the voxels in point order.
    std::uint32_t* K = key32_.data();
    std::size_t i1 = 0;
    const FloatXyz f = cloud_xyz(cloud);
    if (f.data != nullptr && f.stride >= 3) i1 = detail::voxel_dense_keys(f, n, key_of, K);
    for (std::size_t i = i1; i < n; ++i) K[i] = detail::voxel_dense_key(key_of, cloud_point(cloud, i));
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t key = K[i];
      if (key == kNoKey) continue;
      const Eigen::Vector3f p = cloud_point(cloud, i);
      std::uint32_t s = slot_[key];
      if (s == kEmpty) {
        s = static_cast<std::uint32_t>(m++);
        slot_[key] = s;
        key_[s] = key;
        sum_[s] = p;
        count_[s] = 1;
        if constexpr (kTagged<Cloud>) {
          const bool two = cloud.camera[i] == 2;
          cam2_[s] = two;
          sum2_[s] = two ? p : Eigen::Vector3f::Zero();
        }
      } else {
        sum_[s] += p;
        ++count_[s];
        if constexpr (kTagged<Cloud>) {
          if (cloud.camera[i] == 2) {
            ++cam2_[s];
            sum2_[s] += p;
          }
        }
      }
    }
    grow(index_, m);
    for (std::size_t j = 0; j < m; ++j) {
      index_[j] = static_cast<std::uint32_t>(j);
      slot_[key_[j]] = kEmpty;
    }
    return m;
  }

  // Pass 2, larger grids: (key, point) pairs of the finite points, to be sorted. Returns them.
  template <class Cloud>
  std::size_t key_points(const Cloud& cloud, const KeyMap& key_of) {
    const std::size_t n = cloud_size(cloud);
    grow(key_, n);
    grow(index_, n);
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = cloud_point(cloud, i);
      if (!detail::finite_xyz(p)) continue;
      key_[m] = key_of(p);
      index_[m++] = static_cast<std::uint32_t>(i);
    }
    return m;
  }

  // Pass 3: centroids in key order (runs of equal keys when sorted point by point).
  template <class Cloud>
  void centroids(const Cloud& cloud, std::size_t m, bool dense, std::vector<Eigen::Vector3f>& out) {
    out.reserve(m);
    if constexpr (kTagged<Cloud>) cameras_.reserve(m);
    std::size_t j = 0;
    while (j < m) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero(), sum2 = Eigen::Vector3f::Zero();
      std::size_t count = 0, cam2 = 0, e = j;
      for (; e < m && key_[e] == key_[j]; ++e) {
        if (dense) {
          sum += sum_[index_[e]];
          count += count_[index_[e]];
          if constexpr (kTagged<Cloud>) {
            cam2 += cam2_[index_[e]];
            sum2 += sum2_[index_[e]];
          }
        } else {
          sum += cloud_point(cloud, index_[e]);
          ++count;
          if constexpr (kTagged<Cloud>) {
            if (cloud.camera[index_[e]] == 2) {
              ++cam2;
              sum2 += cloud_point(cloud, index_[e]);
            }
          }
        }
      }
      if (count >= settings.min_points_per_voxel) {
        out.push_back(sum / static_cast<float>(count));
        if constexpr (kTagged<Cloud>) {
          VoxelCameras c;
          c.n1 = static_cast<std::uint32_t>(count - cam2);
          c.n2 = static_cast<std::uint32_t>(cam2);
          if (c.n1 > 0 && c.n2 > 0)
            c.gap_cam1 = sum2 / static_cast<float>(c.n2) - (sum - sum2) / static_cast<float>(c.n1);
          cameras_.push_back(c);
        }
      }
      j = e;
    }
  }

  void radix_sort(std::size_t m, std::uint64_t max_key) {
    constexpr int kBits = 11;
    constexpr std::size_t kBuckets = std::size_t{1} << kBits;
    grow(key_tmp_, m);
    grow(index_tmp_, m);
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

  // Buffers only grow: shrinking and regrowing each frame would zero-fill them every time.
  template <class V>
  static void grow(V& v, std::size_t n) {
    if (v.size() < n) v.resize(n);
  }

  static constexpr std::uint64_t kDenseCells = std::uint64_t{1} << 22;  // 16 MiB of slots at most
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  static constexpr std::uint32_t kNoKey = detail::kVoxelNoKey;  // a non-finite point's key

  std::vector<Eigen::Vector3f> sum_;
  std::vector<Eigen::Vector3f> sum2_;                // per voxel: the sum of camera 2's points
  std::vector<std::uint32_t> count_, cam2_, slot_;  // per voxel: points, camera 2's points; key -> voxel
  std::vector<VoxelCameras> cameras_;                // per output voxel
  std::vector<std::uint32_t> index_, index_tmp_;
  std::vector<std::uint64_t> key_, key_tmp_;
  std::vector<std::uint32_t> key32_;  // dense keys of the points, in point order
};

}  // namespace asee
