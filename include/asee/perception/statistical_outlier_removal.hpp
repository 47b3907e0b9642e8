// SPDX-License-Identifier: MIT
// Stage g: statistical outlier removal (the paper, Sec. II-C), as pcl::StatisticalOutlierRemoval:
// d_i = mean distance from point i to its k nearest neighbours (itself excluded); with the
// sample mean mu and sample standard deviation sigma of all d_i, keep the points with
// d_i <= mu + std_mul * sigma. Exact kNN on a uniform grid; candidates of a cell are gathered
// once for all the points in it.
#pragma once

#include "asee/core/stage_result.hpp"
#include "asee/search/grid_index.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace asee {

class StatisticalOutlierRemoval {
 public:
  struct Settings {
    std::size_t k = 50;   ///< neighbours per point [points] (the PCL chain of the paper's setup)
    double std_mul = 1.0;  ///< threshold in standard deviations [1]
  } settings;

  /// Filters `points` (finite, e.g. the voxel grid's output) into `kept` (indices into points).
  /// With fewer than k + 1 points, each point uses all the others.
  StageResult apply(const std::vector<Eigen::Vector3f>& points, std::vector<std::uint32_t>& kept) {
    kept.clear();
    StageResult r;
    const std::size_t n = points.size();
    r.points_in = n;
    if (settings.k == 0 || !std::isfinite(settings.std_mul)) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    if (n < 2) {
      r.status = n == 0 ? Status::kEmptyInput : Status::kTooFewPoints;
      return r;
    }
    for (const auto& p : points) {
      if (!p.allFinite()) {
        r.status = Status::kNonFiniteInput;
        return r;
      }
    }
    const std::size_t kk = std::min(settings.k, n - 1);  // neighbours besides the point itself
    const Status gs = grid_.build(points, cell_for(points, kk));
    if (gs != Status::kOk) {
      r.status = gs;
      return r;
    }
    mean_dist_.resize(n);
    mean_distances(points, kk);
    // Sample mean and standard deviation, accumulated in double as PCL does.
    double sum = 0.0, sq = 0.0;
    for (float d : mean_dist_) {
      sum += d;
      sq += static_cast<double>(d) * d;
    }
    const double mean = sum / static_cast<double>(n);
    const double var = std::max(0.0, (sq - sum * sum / static_cast<double>(n)) / static_cast<double>(n - 1));
    threshold_ = mean + settings.std_mul * std::sqrt(var);
    kept.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!(static_cast<double>(mean_dist_[i]) > threshold_)) kept.push_back(static_cast<std::uint32_t>(i));
    }
    r.points_out = kept.size();
    r.status = kept.empty() ? Status::kEmptyInput : Status::kOk;
    return r;
  }

  /// The last call's per-point mean neighbour distance [m] and threshold [m].
  const std::vector<float>& mean_distances() const { return mean_dist_; }
  double threshold() const { return threshold_; }

 private:
  // Cell edge near the expected k-th neighbour distance of a surface sampled over the cloud's
  // x-y footprint; any value is exact, this one keeps the candidate lists short.
  static float cell_for(const std::vector<Eigen::Vector3f>& pts, std::size_t k) {
    Eigen::Vector3f lo = pts[0], hi = pts[0];
    for (const auto& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Eigen::Vector3f e = (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-6f));
    // Footprint: the two largest extents (a surface seen by a camera).
    float a = e.x(), b = e.y(), c = e.z();
    if (a < b) std::swap(a, b);
    if (b < c) std::swap(b, c);
    const double density = static_cast<double>(pts.size()) / (static_cast<double>(a) * b);  // [1/m^2]
    const double dk = std::sqrt(static_cast<double>(k + 1) / (3.14159265358979 * density));
    return static_cast<float>(std::max(dk, 1e-6));
  }

  void mean_distances(const std::vector<Eigen::Vector3f>& points, std::size_t kk) {
    const Eigen::Vector3i dims = grid_.dims();
    const std::size_t kq = kk + 1;  // the point itself is among the candidates
    for (int cz = 0; cz < dims.z(); ++cz) {
      for (int cy = 0; cy < dims.y(); ++cy) {
        for (int cx = 0; cx < dims.x(); ++cx) {
          const Eigen::Vector3i c(cx, cy, cz);
          const std::uint32_t lin = grid_.linear(c);
          const std::uint32_t qb = grid_.start(lin), qe = grid_.start(lin + 1);
          if (qb == qe) continue;
          // Candidates: the 3x3x3 block around the cell, as contiguous x-runs of the CSR arrays.
          const Eigen::Vector3i c0 = (c.array() - 1).max(0).matrix();
          const Eigen::Vector3i c1 = (c.array() + 1).min(dims.array() - 1).matrix();
          cx_.clear();
          cy_.clear();
          cz_.clear();
          for (int z = c0.z(); z <= c1.z(); ++z) {
            for (int y = c0.y(); y <= c1.y(); ++y) {
              const std::uint32_t b = grid_.start(grid_.linear({c0.x(), y, z}));
              const std::uint32_t e = grid_.start(grid_.linear({c1.x(), y, z}) + 1);
              cx_.insert(cx_.end(), grid_.xs() + b, grid_.xs() + e);
              cy_.insert(cy_.end(), grid_.ys() + b, grid_.ys() + e);
              cz_.insert(cz_.end(), grid_.zs() + b, grid_.zs() + e);
            }
          }
          const std::size_t nc = cx_.size();
          d2_.resize(nc);
          for (std::uint32_t qi = qb; qi < qe; ++qi) {
            const Eigen::Vector3f q(grid_.xs()[qi], grid_.ys()[qi], grid_.zs()[qi]);
            const std::uint32_t id = grid_.ids()[qi];
            bool exact = false;
            if (nc >= kq) {
              const float* X = cx_.data();
              const float* Y = cy_.data();
              const float* Z = cz_.data();
              float* D = d2_.data();
              for (std::size_t j = 0; j < nc; ++j) {
                const float dx = X[j] - q.x(), dy = Y[j] - q.y(), dz = Z[j] - q.z();
                D[j] = dx * dx + dy * dy + dz * dz;
              }
              std::nth_element(d2_.begin(), d2_.begin() + static_cast<std::ptrdiff_t>(kq - 1), d2_.end());
              const float g = grid_.guaranteed_radius(q, c0, c1);
              if (d2_[kq - 1] <= g * g) {
                mean_dist_[id] = mean_of_roots(d2_.data(), kq, kk);
                exact = true;
              }
            }
            if (!exact) {  // the block did not hold the k nearest for sure: widen the search
              knn_.resize(kq);
              const std::size_t got = grid_.knn_sq_dists(q, kq, scratch_, knn_.data());
              mean_dist_[id] = mean_of_roots(knn_.data(), got, kk);
            }
            (void)points;
          }
        }
      }
    }
  }

  // Mean of sqrt over the m smallest squared distances, one of which is the point's own zero.
  static float mean_of_roots(const float* d2, std::size_t m, std::size_t kk) {
    double s = 0.0;
    for (std::size_t j = 0; j < m; ++j) s += std::sqrt(static_cast<double>(d2[j]));
    return static_cast<float>(s / static_cast<double>(kk));
  }

  GridIndex grid_;
  std::vector<float> mean_dist_, cx_, cy_, cz_, d2_, knn_, scratch_;
  double threshold_ = 0.0;
};

}  // namespace asee
