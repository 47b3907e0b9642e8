// SPDX-License-Identifier: MIT
// GridIndex: a uniform grid over a point set, stored as a counting-sorted (CSR) copy of the points,
// for exact radius and k-nearest-neighbour queries. Cells are visited in growing cubic shells
// until the k-th distance is below the distance to the unsearched space, so results are exact for
// any cell size; the cell size only changes the speed. Buffers are reused across builds.
#pragma once

#include "asee/core/status.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

namespace asee {

class GridIndex {
 public:
  /// Floats of slack after the coordinate arrays: batch readers may copy whole chunks this long.
  static constexpr std::size_t kSlack = 8;

  /// Largest number of cells the grid may use; the cell edge grows to respect it.
  std::size_t max_cells = std::size_t{1} << 21;

  /// Builds over `points` (all must be finite) with cell edge `cell` [m].
  Status build(const std::vector<Eigen::Vector3f>& points, float cell) {
    const std::size_t n = points.size();
    n_ = n;
    if (!(cell > 0.0f) || !std::isfinite(cell)) return Status::kInvalidArgument;
    if (n == 0) {
      dims_ = Eigen::Vector3i::Zero();
      start_.assign(1, 0);
      return Status::kEmptyInput;
    }
    Eigen::Vector3f lo = points[0], hi = points[0];
    for (const auto& p : points) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if (!lo.allFinite() || !hi.allFinite()) return Status::kNonFiniteInput;
    const Eigen::Vector3f ext = hi - lo;
    if (!(ext.maxCoeff() < 1.0e6f)) return Status::kInvalidArgument;
    // Grow the cell until the grid fits max_cells.
    for (;;) {
      const Eigen::Vector3f d = (ext / cell).array().floor() + 1.0f;
      if (static_cast<double>(d.x()) * d.y() * d.z() <= static_cast<double>(max_cells)) {
        dims_ = d.cast<int>();
        break;
      }
      cell *= 1.5f;
    }
    cell_ = cell;
    inv_cell_ = 1.0f / cell;
    origin_ = lo;
    const std::size_t ncell = static_cast<std::size_t>(dims_.x()) * dims_.y() * dims_.z();
    start_.assign(ncell + 1, 0);
    cell_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t c = linear(cell_coords(points[i]));
      cell_of_[i] = c;
      ++start_[c + 1];
    }
    for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
    fill_.assign(start_.begin(), start_.end() - 1);
    x_.resize(n + kSlack);
    y_.resize(n + kSlack);
    z_.resize(n + kSlack);
    id_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t dst = fill_[cell_of_[i]]++;
      x_[dst] = points[i].x();
      y_[dst] = points[i].y();
      z_[dst] = points[i].z();
      id_[dst] = static_cast<std::uint32_t>(i);
    }
    return Status::kOk;
  }

  std::size_t size() const { return n_; }
  float cell() const { return cell_; }
  const Eigen::Vector3i& dims() const { return dims_; }

  /// Integer cell of a point, clamped to the grid.
  Eigen::Vector3i cell_coords(const Eigen::Vector3f& p) const {
    Eigen::Vector3i c = ((p - origin_) * inv_cell_).array().floor().cast<int>();
    return c.cwiseMax(Eigen::Vector3i::Zero()).cwiseMin(dims_ - Eigen::Vector3i::Ones());
  }
  std::uint32_t linear(const Eigen::Vector3i& c) const {
    return static_cast<std::uint32_t>((static_cast<std::size_t>(c.z()) * dims_.y() + c.y()) * dims_.x() + c.x());
  }

  /// CSR range [first, last) of the points in cells x0..x1 of row (y, z): one contiguous run.
  struct Run {
    std::uint32_t first, last;
  };
  Run run(int y, int z, int x0, int x1) const {
    const std::size_t row = (static_cast<std::size_t>(z) * dims_.y() + static_cast<std::size_t>(y)) * dims_.x();
    return {start_[row + static_cast<std::size_t>(x0)], start_[row + static_cast<std::size_t>(x1) + 1]};
  }

  /// Calls f(first, last) with the run of every row of the block of cells [c0, c1] (inside the grid).
  /// The grid's sizes and CSR pointer are held in locals: f may store through pointers the
  /// compiler cannot tell apart from them (a byte array aliases anything), and would otherwise
  /// make it reload them every row.
  template <class F>
  void for_each_run(const Eigen::Vector3i& c0, const Eigen::Vector3i& c1, F&& f) const {
    const std::uint32_t* start = start_.data();
    const std::size_t dx = static_cast<std::size_t>(dims_.x()), dy = static_cast<std::size_t>(dims_.y());
    const std::size_t x0 = static_cast<std::size_t>(c0.x()), x1 = static_cast<std::size_t>(c1.x()) + 1;
    for (int z = c0.z(); z <= c1.z(); ++z) {
      for (int y = c0.y(); y <= c1.y(); ++y) {
        const std::size_t row = (static_cast<std::size_t>(z) * dy + static_cast<std::size_t>(y)) * dx;
        f(start[row + x0], start[row + x1]);
      }
    }
  }

  /// Calls f(original_index, squared_distance) for every point with |p - q| <= radius.
  template <class F>
  void for_each_in_radius(const Eigen::Vector3f& q, float radius, F&& f) const {
    if (n_ == 0 || !(radius >= 0.0f)) return;
    const float r2 = radius * radius;
    const Eigen::Vector3i c0 = cell_coords(q - Eigen::Vector3f::Constant(radius));
    const Eigen::Vector3i c1 = cell_coords(q + Eigen::Vector3f::Constant(radius));
    for_each_run(c0, c1, [&](std::uint32_t b, std::uint32_t e) {
      for (std::uint32_t j = b; j < e; ++j) {
        const float dx = x_[j] - q.x(), dy = y_[j] - q.y(), dz = z_[j] - q.z();
        const float d2 = dx * dx + dy * dy + dz * dz;
        if (d2 <= r2) f(id_[j], d2);
      }
    });
  }

  /// Squared distances of the k nearest points to q (q itself included if it is in the set),
  /// ascending, written to dist2[0..returned). Returns min(k, size()). Exact for any first_ring
  /// (the shell to start from, >= 1; callers that know the answer lies farther skip ahead).
  std::size_t knn_sq_dists(const Eigen::Vector3f& q, std::size_t k, std::vector<float>& scratch, float* dist2,
                           int first_ring = 1) const {
    if (n_ == 0 || k == 0) return 0;
    k = std::min(k, n_);
    const Eigen::Vector3i c = cell_coords(q);
    const int max_ring = dims_.maxCoeff();
    for (int ring = std::max(first_ring, 1);; ++ring) {
      const Eigen::Vector3i c0 = (c.array() - ring).max(0).matrix();
      const Eigen::Vector3i c1 = (c.array() + ring).min(dims_.array() - 1).matrix();
      scratch.clear();
      for_each_run(c0, c1, [&](std::uint32_t b, std::uint32_t e) {
        for (std::uint32_t j = b; j < e; ++j) {
          const float dx = x_[j] - q.x(), dy = y_[j] - q.y(), dz = z_[j] - q.z();
          scratch.push_back(dx * dx + dy * dy + dz * dz);
        }
      });
      const bool whole = (c0.array() == 0).all() && (c1.array() == dims_.array() - 1).all();
      if (scratch.size() >= k) {
        std::nth_element(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(k - 1), scratch.end());
        const float dk2 = scratch[k - 1];
        const float g = guaranteed_radius(q, c0, c1);
        if (whole || dk2 <= g * g) {
          std::sort(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(k));
          std::copy(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(k), dist2);
          return k;
        }
      }
      if (whole || ring > max_ring) {  // cannot happen when scratch.size() >= k is reachable
        std::sort(scratch.begin(), scratch.end());
        const std::size_t m = std::min(k, scratch.size());
        std::copy(scratch.begin(), scratch.begin() + static_cast<std::ptrdiff_t>(m), dist2);
        return m;
      }
    }
  }

  /// Distance from q to the nearest face of the searched block [c0, c1] that borders unsearched
  /// cells (faces on the grid's boundary border nothing) [m].
  float guaranteed_radius(const Eigen::Vector3f& q, const Eigen::Vector3i& c0, const Eigen::Vector3i& c1) const {
    float g = std::numeric_limits<float>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (c0[a] > 0) g = std::min(g, q[a] - (origin_[a] + static_cast<float>(c0[a]) * cell_));
      if (c1[a] < dims_[a] - 1) g = std::min(g, (origin_[a] + static_cast<float>(c1[a] + 1) * cell_) - q[a]);
    }
    return std::max(g, 0.0f);
  }

  // CSR access for batch algorithms (SOR): points of cell c are [start(c), start(c + 1)).
  std::uint32_t start(std::size_t c) const { return start_[c]; }
  const float* xs() const { return x_.data(); }
  const float* ys() const { return y_.data(); }
  const float* zs() const { return z_.data(); }
  const std::uint32_t* ids() const { return id_.data(); }
  const Eigen::Vector3f& origin() const { return origin_; }

 private:
  std::size_t n_ = 0;
  float cell_ = 1.0f, inv_cell_ = 1.0f;
  Eigen::Vector3f origin_ = Eigen::Vector3f::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<std::uint32_t> start_, fill_, cell_of_, id_;
  std::vector<float> x_, y_, z_;
};

}  // namespace asee
