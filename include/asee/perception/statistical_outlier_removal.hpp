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
#include <limits>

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
    mean_distances(kk);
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
  // Cell edge: half the k-th neighbour distance seen in the last frame (a block of 5 x 5 x 5
  // cells then nearly always holds the k nearest), or an estimate from the x-y footprint on the
  // first frame. Any value is exact; this one keeps the candidate lists short.
  float cell_for(const std::vector<Eigen::Vector3f>& pts, std::size_t k) const {
    if (last_mean_dk_ > 0.0) {  // a non-finite edge (a frame of far-apart points) falls back below
      const float c = static_cast<float>(1.3 * last_mean_dk_ / kRing);
      if (c > 0.0f && std::isfinite(c)) return c;
    }
    Eigen::Vector3f lo = pts[0], hi = pts[0];
    for (const auto& p : pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Eigen::Vector3f e = (hi - lo).cwiseMax(Eigen::Vector3f::Constant(1e-6f));
    float a = e.x(), b = e.y(), c = e.z();  // footprint: the two largest extents
    if (a < b) std::swap(a, b);
    if (b < c) std::swap(b, c);
    const double density = static_cast<double>(pts.size()) / (static_cast<double>(a) * b);  // [1/m^2]
    const double dk = std::sqrt(static_cast<double>(k + 1) / (3.14159265358979 * density));
    return static_cast<float>(std::max(dk / kRing, 1e-6));
  }

  void mean_distances(std::size_t kk) {
    const Eigen::Vector3i dims = grid_.dims();
    const std::size_t kq = kk + 1;  // the point itself is among the candidates
    double dk_sum = 0.0;
    Eigen::Vector3f q_prev = Eigen::Vector3f::Zero();  // the bound carries across cells
    float dk_prev = -1.0f;
    for (int cz = 0; cz < dims.z(); ++cz) {
      for (int cy = 0; cy < dims.y(); ++cy) {
        for (int cx = 0; cx < dims.x(); ++cx) {
          const Eigen::Vector3i c(cx, cy, cz);
          const std::uint32_t lin = grid_.linear(c);
          const std::uint32_t qb = grid_.start(lin), qe = grid_.start(lin + 1);
          if (qb == qe) continue;
          // Candidates: the block of cells around this one, as contiguous x-runs of the CSR arrays.
          const Eigen::Vector3i c0 = (c.array() - kRing).max(0).matrix();
          const Eigen::Vector3i c1 = (c.array() + kRing).min(dims.array() - 1).matrix();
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
          sel_.resize(nc);
          for (std::uint32_t qi = qb; qi < qe; ++qi) {
            const Eigen::Vector3f q(grid_.xs()[qi], grid_.ys()[qi], grid_.zs()[qi]);
            const std::uint32_t id = grid_.ids()[qi];
            float dk2 = -1.0f;
            if (nc >= kq) {
              const float* X = cx_.data();
              const float* Y = cy_.data();
              const float* Z = cz_.data();
              float* D = d2_.data();
              for (std::size_t j = 0; j < nc; ++j) {
                const float dx = X[j] - q.x(), dy = Y[j] - q.y(), dz = Z[j] - q.z();
                D[j] = dx * dx + dy * dy + dz * dz;
              }
              // The previous query's k-th distance plus the step bounds this one's from above, and
              // minus the step from below (triangle inequality): only candidates inside the upper
              // bound can be among the k + 1 nearest.
              float* S = D;
              std::size_t m = nc;
              float lo = -1.0f, hi = std::numeric_limits<float>::infinity();
              if (dk_prev >= 0.0f) {
                const float step = (q - q_prev).norm();
                const float up = (dk_prev + step) * 1.0001f + 1e-9f;
                const float down = (dk_prev - step) * 0.9999f - 1e-9f;
                float* T = sel_.data();
                std::size_t t = 0;
                const float up2 = up * up;
                for (std::size_t j = 0; j < nc; ++j) {
                  T[t] = D[j];
                  t += D[j] <= up2;
                }
                if (t >= kq) {
                  S = T;
                  m = t;
                  hi = up2;
                  if (down > 0.0f) lo = down * down;
                }
              }
              float kth2 = 0.0f;
              const double sum = sum_roots_of_smallest(S, m, kq, lo, hi, kth2);
              const float g = grid_.guaranteed_radius(q, c0, c1);
              if (kth2 <= g * g) {
                dk2 = kth2;
                mean_dist_[id] = static_cast<float>(sum / static_cast<double>(kk));
              }
            }
            if (dk2 < 0.0f) {  // the block did not hold the k nearest for sure: widen the search
              knn_.resize(kq);
              const std::size_t got = grid_.knn_sq_dists(q, kq, scratch_, knn_.data(), kRing + 1);
              mean_dist_[id] = mean_of_roots(knn_.data(), got, kk);
              dk2 = got > 0 ? knn_[got - 1] : 0.0f;
            }
            dk_prev = std::sqrt(dk2);
            q_prev = q;
            dk_sum += dk_prev;
          }
        }
      }
    }
    last_mean_dk_ = dk_sum / static_cast<double>(grid_.size());
    if (!std::isfinite(last_mean_dk_)) last_mean_dk_ = 0.0;  // never carry a bad edge to the next frame
  }

  // Sum of sqrt over the kq smallest of d[0..m) (m >= kq), and the kq-th smallest in kth.
  // Bisection on the value with branch-free counting: count(d <= lo) < kq <= count(d <= hi)
  // holds throughout; it ends when {d <= hi} has exactly kq members, or when lo and hi are
  // adjacent floats (ties at hi, each contributing sqrt(hi)). Exact, no reordering.
  static double sum_roots_of_smallest(const float* d, std::size_t m, std::size_t kq, float lo, float hi, float& kth) {
    auto count_le = [d, m](float x) {
      std::size_t c = 0;
      for (std::size_t j = 0; j < m; ++j) c += d[j] <= x;
      return c;
    };
    if (!(lo < hi) || count_le(lo) >= kq) lo = -1.0f;  // nothing is <= -1
    std::size_t chi = count_le(hi);
    if (chi < kq) {
      hi = *std::max_element(d, d + m);
      chi = m;
    }
    while (chi != kq) {
      const float mid = lo + 0.5f * (hi - lo);
      if (!(mid > lo && mid < hi)) break;  // lo and hi are adjacent floats
      const std::size_t c = count_le(mid);
      if (c >= kq) {
        hi = mid;
        chi = c;
      } else {
        lo = mid;
      }
    }
    // Branch-free masked sum in four float lanes (sqrt of a float, as pcl sums them).
    const float cut = chi == kq ? hi : lo;
    float acc[4] = {0.0f, 0.0f, 0.0f, 0.0f}, top4[4] = {-1.0f, -1.0f, -1.0f, -1.0f};
    std::size_t below = 0, j = 0;
    for (; j + 4 <= m; j += 4) {
      for (int l = 0; l < 4; ++l) {
        const float v = d[j + l];
        const bool in = v <= cut;
        acc[l] += in ? std::sqrt(v) : 0.0f;
        top4[l] = in && v > top4[l] ? v : top4[l];
        below += in;
      }
    }
    for (; j < m; ++j) {
      const float v = d[j];
      const bool in = v <= cut;
      acc[0] += in ? std::sqrt(v) : 0.0f;
      top4[0] = in && v > top4[0] ? v : top4[0];
      below += in;
    }
    double sum = static_cast<double>(acc[0]) + acc[1] + acc[2] + acc[3];
    float top = std::max(std::max(top4[0], top4[1]), std::max(top4[2], top4[3]));
    if (chi != kq) {  // ties at hi fill the remaining places
      sum += static_cast<double>(kq - below) * std::sqrt(hi);
      top = hi;
    }
    kth = top;
    return sum;
  }

  // Mean of sqrt over the m smallest squared distances, one of which is the point's own zero.
  static float mean_of_roots(const float* d2, std::size_t m, std::size_t kk) {
    double s = 0.0;
    for (std::size_t j = 0; j < m; ++j) s += std::sqrt(static_cast<double>(d2[j]));
    return static_cast<float>(s / static_cast<double>(kk));
  }

  GridIndex grid_;
  static constexpr int kRing = 2;  // cells searched on each side of the query's cell
  std::vector<float> mean_dist_, cx_, cy_, cz_, d2_, sel_, knn_, scratch_;
  double last_mean_dk_ = 0.0;
  double threshold_ = 0.0;
};

}  // namespace asee
