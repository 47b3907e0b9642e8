// SPDX-License-Identifier: MIT
// Stage f: voxel grid (the paper, Sec. II-C), one point per occupied voxel at the centroid of its
// points. Voxel membership, output order and centroids follow pcl::VoxelGrid: voxel (i, j, k) =
// floor(p * (1 / leaf)) in float arithmetic, voxels ordered by PCL's linear index
// i + j * nx + k * nx * ny (relative to the cloud's minimum voxel), centroid = float mean.
// Points are summed into their voxel through a dense key -> voxel table, and only the voxels are
// ordered (LSD radix sort over preallocated buffers); a grid too large for the table sorts the
// points instead. O(n), no allocation in steady state. Centroids are float sums like PCL's, in
// another order (they agree to float rounding, < 1e-6 m).
#pragma once

#include "asee/core/simd.hpp"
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

  /// Pre-sizes the work buffers for clouds of up to n points.
  void reserve(std::size_t n) {
    sum_.reserve(n);
    count_.reserve(n);
    index_.reserve(n);
    key_.reserve(n);
    key_tmp_.reserve(n);
    index_tmp_.reserve(n);
    key32_.reserve(n);
  }

 private:
  // Linear voxel key of a point relative to the minimum voxel (lo) [1].
  struct KeyMap {
    float inv;
    int lx, ly, lz;
    std::uint64_t nx, ny;
    ASEE_INLINE std::uint64_t operator()(const Eigen::Vector3f& p) const {
      const auto kx = static_cast<std::uint64_t>(floor_int(p.x() * inv) - lx);
      const auto ky = static_cast<std::uint64_t>(floor_int(p.y() * inv) - ly);
      const auto kz = static_cast<std::uint64_t>(floor_int(p.z() * inv) - lz);
      return kx + (ky + kz * ny) * nx;
    }
  };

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
#ifdef ASEE_SSE2
    i0 = bounds_sse2(cloud_xyz(cloud), n, lx, ly, lz, hx, hy, hz);
#endif
    for (std::size_t i = i0; i < n; ++i) {
      const Eigen::Vector3f p = cloud_point(cloud, i);
      const float x = p.x(), y = p.y(), z = p.z();
      lx = x < lx ? x : lx;
      ly = y < ly ? y : ly;
      lz = z < lz ? z : lz;
      hx = x > hx ? x : hx;
      hy = y > hy ? y : hy;
      hz = z > hz ? z : hz;
    }
    pmin = Eigen::Array3f(lx, ly, lz);
    pmax = Eigen::Array3f(hx, hy, hz);
    if (pmin.allFinite() && pmax.allFinite()) return Status::kOk;
    pmin.setConstant(kInf);
    pmax.setConstant(-kInf);
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = cloud_point(cloud, i);
      if (!finite_xyz(p)) continue;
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
    grow(key32_, n);
    // The keys first, four points at a time where the coordinates are floats in memory
    // (kNoKey marks a non-finite point), then the voxels in point order.
    std::uint32_t* K = key32_.data();
    std::size_t i1 = 0;
#ifdef ASEE_SSE2
    i1 = dense_keys_sse2(cloud_xyz(cloud), n, key_of, K);
#endif
    for (std::size_t i = i1; i < n; ++i) {
      const Eigen::Vector3f p = cloud_point(cloud, i);
      K[i] = finite_xyz(p) ? static_cast<std::uint32_t>(key_of(p)) : kNoKey;
    }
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
      } else {
        sum_[s] += p;
        ++count_[s];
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
      if (!finite_xyz(p)) continue;
      key_[m] = key_of(p);
      index_[m++] = static_cast<std::uint32_t>(i);
    }
    return m;
  }

  // Pass 3: centroids in key order (runs of equal keys when sorted point by point).
  template <class Cloud>
  void centroids(const Cloud& cloud, std::size_t m, bool dense, std::vector<Eigen::Vector3f>& out) const {
    out.reserve(m);
    std::size_t j = 0;
    while (j < m) {
      Eigen::Vector3f sum = Eigen::Vector3f::Zero();
      std::size_t count = 0, e = j;
      for (; e < m && key_[e] == key_[j]; ++e) {
        if (dense) {
          sum += sum_[index_[e]];
          count += count_[index_[e]];
        } else {
          sum += cloud_point(cloud, index_[e]);
          ++count;
        }
      }
      if (count >= settings.min_points_per_voxel) out.push_back(sum / static_cast<float>(count));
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


#ifdef ASEE_SSE2
  // Points i..i+3 of the cloud's float coordinates as x, y, z lanes.
  ASEE_INLINE static void load4(const FloatXyz& f, std::size_t i, __m128& x, __m128& y, __m128& z) {
    if (f.stride == 3) {
      load_xyz4_packed(f.data + 3 * i, x, y, z);
    } else {
      load_xyz4_strided(f.data + f.stride * i, f.stride, x, y, z);
    }
  }

  // Pass 1 four points at a time: min/max lanes with the scalar loop's NaN rule (minps keeps
  // the accumulator when the point's coordinate is NaN). Returns the points done.
  static std::size_t bounds_sse2(const FloatXyz& f, std::size_t n, float& lx, float& ly, float& lz, float& hx,
                                 float& hy, float& hz) {
    if (f.data == nullptr || f.stride < 3) return 0;
    __m128 vlx = _mm_set1_ps(lx), vly = _mm_set1_ps(ly), vlz = _mm_set1_ps(lz);
    __m128 vhx = _mm_set1_ps(hx), vhy = _mm_set1_ps(hy), vhz = _mm_set1_ps(hz);
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      __m128 x, y, z;
      load4(f, i, x, y, z);
      vlx = _mm_min_ps(x, vlx);
      vly = _mm_min_ps(y, vly);
      vlz = _mm_min_ps(z, vlz);
      vhx = _mm_max_ps(x, vhx);
      vhy = _mm_max_ps(y, vhy);
      vhz = _mm_max_ps(z, vhz);
    }
    alignas(16) float l[6][4];
    _mm_store_ps(l[0], vlx);
    _mm_store_ps(l[1], vly);
    _mm_store_ps(l[2], vlz);
    _mm_store_ps(l[3], vhx);
    _mm_store_ps(l[4], vhy);
    _mm_store_ps(l[5], vhz);
    for (int k = 0; k < 4; ++k) {
      lx = std::min(lx, l[0][k]);
      ly = std::min(ly, l[1][k]);
      lz = std::min(lz, l[2][k]);
      hx = std::max(hx, l[3][k]);
      hy = std::max(hy, l[4][k]);
      hz = std::max(hz, l[5][k]);
    }
    return i;
  }

  // Dense keys four points at a time, in float: every term is an integer below 2^24 (cells <=
  // kDenseCells), so kx + (ky + kz ny) nx is exact and equals KeyMap's; floor(v) is
  // trunc(v) - (v < trunc(v)) as in floor_int. Returns the points done.
  static std::size_t dense_keys_sse2(const FloatXyz& f, std::size_t n, const KeyMap& km, std::uint32_t* K) {
    if (f.data == nullptr || f.stride < 3) return 0;
    const __m128 inv = _mm_set1_ps(km.inv), one = _mm_set1_ps(1.0f), zero = _mm_setzero_ps();
    const __m128 lx = _mm_set1_ps(static_cast<float>(km.lx)), ly = _mm_set1_ps(static_cast<float>(km.ly));
    const __m128 lz = _mm_set1_ps(static_cast<float>(km.lz));
    const __m128 nx = _mm_set1_ps(static_cast<float>(km.nx)), ny = _mm_set1_ps(static_cast<float>(km.ny));
    const auto floor4 = [one](__m128 v) {
      const __m128 t = _mm_cvtepi32_ps(_mm_cvttps_epi32(v));
      return _mm_sub_ps(t, _mm_and_ps(_mm_cmplt_ps(v, t), one));
    };
    std::size_t i = 0;
    for (; i + 4 <= n; i += 4) {
      __m128 x, y, z;
      load4(f, i, x, y, z);
      const __m128 finite = _mm_cmpeq_ps(
          _mm_add_ps(_mm_add_ps(_mm_mul_ps(x, zero), _mm_mul_ps(y, zero)), _mm_mul_ps(z, zero)), zero);
      const __m128 kx = _mm_sub_ps(floor4(_mm_mul_ps(x, inv)), lx);
      const __m128 ky = _mm_sub_ps(floor4(_mm_mul_ps(y, inv)), ly);
      const __m128 kz = _mm_sub_ps(floor4(_mm_mul_ps(z, inv)), lz);
      const __m128i key = _mm_cvttps_epi32(_mm_add_ps(kx, _mm_mul_ps(_mm_add_ps(ky, _mm_mul_ps(kz, ny)), nx)));
      const __m128i fin = _mm_castps_si128(finite);
      _mm_storeu_si128(reinterpret_cast<__m128i*>(K + i),
                       _mm_or_si128(_mm_and_si128(fin, key), _mm_andnot_si128(fin, _mm_set1_epi32(-1))));
    }
    return i;
  }
#endif

  // Buffers only grow: shrinking and regrowing each frame would zero-fill them every time.
  template <class V>
  static void grow(V& v, std::size_t n) {
    if (v.size() < n) v.resize(n);
  }

  static constexpr std::uint64_t kDenseCells = std::uint64_t{1} << 22;  // 16 MiB of slots at most
  static constexpr std::uint32_t kEmpty = 0xffffffffu;
  static constexpr std::uint32_t kNoKey = 0xffffffffu;  // a non-finite point's key (keys < kDenseCells)

  // floor for |v| < 2^31 without a libm call (SSE2 has no rounding instruction): exact, since a
  // float of magnitude >= 2^24 is already an integer.
  ASEE_INLINE static int floor_int(float v) {
    const int i = static_cast<int>(v);
    return i - (v < static_cast<float>(i));
  }

  // x * 0 is +-0 for finite x and NaN otherwise: one test for all three coordinates.
  static bool finite_xyz(const Eigen::Vector3f& p) { return p.x() * 0.0f + p.y() * 0.0f + p.z() * 0.0f == 0.0f; }

  std::vector<Eigen::Vector3f> sum_;
  std::vector<std::uint32_t> count_, slot_;
  std::vector<std::uint32_t> index_, index_tmp_;
  std::vector<std::uint64_t> key_, key_tmp_;
  std::vector<std::uint32_t> key32_;  // dense keys of the points, in point order
};

}  // namespace asee
