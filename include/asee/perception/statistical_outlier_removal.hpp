// SPDX-License-Identifier: MIT
// Stage g: statistical outlier removal (the paper, Sec. II-C), as pcl::StatisticalOutlierRemoval:
// d_i = mean distance from point i to its k nearest neighbours (itself excluded); with the
// sample mean mu and sample standard deviation sigma of all d_i, keep the points with
// d_i <= mu + std_mul * sigma. Exact kNN on a uniform grid; candidates of a cell are gathered
// once for all the points in it. How its cells are run is a policy: SerialExecution here,
// TwoThreadExecution in asee/parallel (the same kept points, but for last-bit rounding).
#pragma once

#include "asee/core/setting.hpp"
#include "asee/core/stage_result.hpp"
#include "asee/search/grid_index.hpp"
#include "asee/search/knn_select.hpp"

#include <algorithm>
#include <cstring>
#include <cmath>
#include <cstdint>
#include <limits>

namespace asee {

/// Execution policy of the outlier stage. A policy has `static constexpr int parts` (1 or 2) and
/// `run(part)`, which must call part(p) once for every p < parts, in any order or at once (each
/// part has its own selection state and writes its own points' distances), and allocate nothing
/// in steady state. This one runs the single part on the caller's thread.
struct SerialExecution {
  static constexpr int parts = 1;
  template <class Part>
  void run(Part& part) {
    part(0);
  }
};

template <class Execution = SerialExecution>
class BasicStatisticalOutlierRemoval {
  static_assert(Execution::parts >= 1 && Execution::parts <= 2, "an execution policy runs 1 or 2 parts");

 public:
  struct Settings {
    std::size_t k = 50;   ///< neighbours per point [points] (the PCL chain of the paper's setup)
    double std_mul = 1.0;  ///< threshold in standard deviations [1]
  } settings;

  /// Its settings' one description (pipeline/stage_contract.hpp): f(SettingInfo, field).
  template <class Self, class F>
  static void visit_settings(Self& self, F&& f) {
    f(SettingInfo{"outlier_removal/k", "sor-k", "points",
                  "outlier removal: neighbours per point (the paper's PCL chain)", Range::closed(1, 1000)},
      self.settings.k);
    f(SettingInfo{"outlier_removal/std_mul", "sor-std", "1",
                  "outlier removal: threshold in standard deviations (the paper's PCL chain)", Range::closed(-10, 100)},
      self.settings.std_mul);
  }

  /// Filters `points` into `kept` (indices into points). With fewer than k + 1 finite points,
  /// each point uses all the others. Non-finite points (an organized cloud's holes) are skipped
  /// as pcl::StatisticalOutlierRemoval skips them: nobody's neighbour, in no statistic, and kept
  /// (PCL gives them distance 0).
  StageResult apply(const std::vector<Eigen::Vector3f>& points, std::vector<std::uint32_t>& kept) {
    return apply_in_parts(points, kept, Execution::parts, [this](auto& part) { execution.run(part); });
  }

  /// How the cells are run (its own state, e.g. a helper thread).
  Execution execution;

  /// The last call's per-point mean neighbour distance [m] and threshold [m].
  const std::vector<float>& mean_distances() const { return mean_dist_; }
  double threshold() const { return threshold_; }

 private:
  static constexpr int kMaxParts = 2;

  // apply() with the cells split into `parts` (1 or 2) runs of about equal point counts, run as
  // the execution policy says.
  template <class Run>
  StageResult apply_in_parts(const std::vector<Eigen::Vector3f>& input, std::vector<std::uint32_t>& kept, int parts,
                             Run&& run) {
    kept.clear();
    StageResult r;
    r.points_in = input.size();
    if (settings.k == 0 || !std::isfinite(settings.std_mul)) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    const std::vector<Eigen::Vector3f>& points = finite_points(input);  // input itself when all are
    const std::size_t n = points.size();
    if (n < 2) {
      r.status = n == 0 ? Status::kEmptyInput : Status::kTooFewPoints;
      return r;
    }
    const std::size_t kk = std::min(settings.k, n - 1);  // neighbours besides the point itself
    const Status gs = grid_.build(points, cell_for(points, kk));
    if (gs != Status::kOk) {
      r.status = gs;
      return r;
    }
    mean_dist_.resize(n);
    parts = std::clamp(parts, 1, kMaxParts);
    const std::uint32_t cells = grid_.linear(grid_.dims() - Eigen::Vector3i::Ones()) + 1;
    // Part p covers cells [cut[p], cut[p + 1]); the cut is the first cell at or past half the points.
    std::uint32_t cut[kMaxParts + 1] = {0, cells, cells};
    if (parts == 2) {
      std::uint32_t lo = 0, hi = cells;
      while (lo < hi) {
        const std::uint32_t mid = lo + (hi - lo) / 2;
        if (grid_.start(mid) < n / 2) {
          lo = mid + 1;
        } else {
          hi = mid;
        }
      }
      cut[1] = lo;
    }
    const float guess2 = static_cast<float>(last_mean_dk_ * last_mean_dk_);
    double dk[kMaxParts] = {};  // each part's sum of k-th distances [m]
    auto part = [&](int p) { dk[p] = mean_distances(kk, cut[p], cut[p + 1], guess2, part_[p]); };
    run(part);
    double dk_sum = 0.0;
    for (int p = 0; p < parts; ++p) dk_sum += dk[p];
    last_mean_dk_ = dk_sum / static_cast<double>(grid_.size());
    if (!std::isfinite(last_mean_dk_)) last_mean_dk_ = 0.0;  // never carry a bad edge to the next frame
    // Sample mean and standard deviation, accumulated in double as PCL does.
    double sum = 0.0, sq = 0.0;
    for (float d : mean_dist_) {
      sum += d;
      sq += static_cast<double>(d) * d;
    }
    const double mean = sum / static_cast<double>(n);
    const double var = std::max(0.0, (sq - sum * sum / static_cast<double>(n)) / static_cast<double>(n - 1));
    threshold_ = mean + settings.std_mul * std::sqrt(var);
    kept.reserve(input.size());
    if (&points == &input) {
      for (std::size_t i = 0; i < n; ++i) {
        if (!(static_cast<double>(mean_dist_[i]) > threshold_)) kept.push_back(static_cast<std::uint32_t>(i));
      }
    } else {
      // Back to the input's indices; mean_dist_ too (0 at a hole, as PCL's distances). Moving
      // from the back is safe: finite_ids_[j] >= j.
      mean_dist_.resize(input.size());
      for (std::size_t j = n; j-- > 0;) mean_dist_[finite_ids_[j]] = mean_dist_[j];
      for (std::size_t i = 0, j = 0; i < input.size(); ++i) {
        const bool hole = j == n || finite_ids_[j] != i;
        if (hole) mean_dist_[i] = 0.0f;
        if (hole || !(static_cast<double>(mean_dist_[i]) > threshold_)) kept.push_back(static_cast<std::uint32_t>(i));
        j += !hole;
      }
    }
    r.points_out = kept.size();
    r.status = kept.empty() ? Status::kEmptyInput : Status::kOk;
    return r;
  }

  // The finite points of `input`: input itself when it has no hole, else a compacted copy in
  // finite_ with their input indices in finite_ids_ (both keep their capacity across frames).
  const std::vector<Eigen::Vector3f>& finite_points(const std::vector<Eigen::Vector3f>& input) {
    std::size_t i = 0;
    while (i < input.size() && input[i].allFinite()) ++i;
    if (i == input.size()) return input;
    finite_.assign(input.begin(), input.begin() + static_cast<std::ptrdiff_t>(i));
    finite_ids_.resize(i);
    for (std::size_t j = 0; j < i; ++j) finite_ids_[j] = static_cast<std::uint32_t>(j);
    for (; i < input.size(); ++i) {
      if (!input[i].allFinite()) continue;
      finite_.push_back(input[i]);
      finite_ids_.push_back(static_cast<std::uint32_t>(i));
    }
    return finite_;
  }

  // Cell edge: about the k-th neighbour distance seen in the last frame (the 3 x 3 x 3 block
  // around a point's cell then holds its k nearest unless the point sits near its cell's face;
  // append_closer_outside covers those), or an estimate from the x-y footprint on the first
  // frame. Any value is exact; this one keeps the work short. Measured on the benchmark scene
  // against a 5 x 5 x 5 block of half-size cells: 16 % less time (fewer, longer gathers shared
  // by more points outweigh the longer candidate lists).
  float cell_for(const std::vector<Eigen::Vector3f>& pts, std::size_t k) const {
    if (last_mean_dk_ > 0.0) {  // a non-finite edge (a frame of far-apart points) falls back below
      const float c = static_cast<float>(1.04 * last_mean_dk_ / kRing);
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

  struct Part;

  // Mean distances of the points in cells [lin_begin, lin_end) (linear order) with the selection
  // state of one part; returns the sum of their k-th distances [m]. guess2 [m^2]: a first guess
  // of the k-th squared distance (the last frame's mean; 0 lets the selection find it), then the
  // previous point's.
  double mean_distances(std::size_t kk, std::uint32_t lin_begin, std::uint32_t lin_end, float guess2, Part& part) {
    const Eigen::Vector3i dims = grid_.dims();
    const std::size_t kq = kk + 1;  // the point itself is among the candidates
    KnnSelect& ks = part.select;
    Block &block = part.cell_block, &wide = part.wide_block;
    double dk_sum = 0.0;
    const auto dx = static_cast<std::uint32_t>(dims.x()), dy = static_cast<std::uint32_t>(dims.y());
    Eigen::Vector3i next(static_cast<int>(lin_begin % dx), static_cast<int>(lin_begin / dx % dy),
                         static_cast<int>(lin_begin / (dx * dy)));
    for (std::uint32_t lin = lin_begin; lin < lin_end; ++lin) {
      const Eigen::Vector3i c = next;  // the coordinates of cell lin
      if (++next.x() == dims.x()) {
        next.x() = 0;
        if (++next.y() == dims.y()) {
          next.y() = 0;
          ++next.z();
        }
      }
      const std::uint32_t qb = grid_.start(lin), qe = grid_.start(lin + 1);
      if (qb == qe) continue;
      // Candidates: the block of cells around this one, gathered once for all its points.
      const Eigen::Vector3i c0 = (c.array() - kRing).max(0).matrix();
      const Eigen::Vector3i c1 = (c.array() + kRing).min(dims.array() - 1).matrix();
      const std::size_t nc = gather(c0, c1, block);
      for (std::uint32_t qi = qb; qi < qe; ++qi) {
        const Eigen::Vector3f q(grid_.xs()[qi], grid_.ys()[qi], grid_.zs()[qi]);
        float kth2 = 0.0f;
        double sum = 0.0;
        bool sure = nc >= kq;  // the block, with what append_closer_outside adds, holds the k nearest
        if (sure) {
          sum = block.select(ks, q, kq, guess2, kth2);
          const float g = grid_.guaranteed_radius(q, c0, c1);
          if (kth2 > g * g) {
            // Near the cloud's edge the k-th distance outgrows the block's guaranteed radius:
            // the points outside the block that are closer than the block's k-th are the only
            // ones that can change the result; select again over the block plus them.
            const std::size_t extra = append_closer_outside(q, c0, c1, kth2, nc, block);
            if (extra > 0) {
              block.pad(nc + extra);
              sum = block.select(ks, q, kq, guess2, kth2);
              block.pad(nc);  // the block again, for the cell's next points
            }
          }
          if (kth2 > 0.0f) guess2 = kth2;
        }
        // The block held fewer than k points: widen ring by ring; the whole grid always holds
        // the k nearest.
        for (int ring = kRing + 1; !sure; ++ring) {
          const Eigen::Vector3i w0 = (c.array() - ring).max(0).matrix();
          const Eigen::Vector3i w1 = (c.array() + ring).min(dims.array() - 1).matrix();
          if (gather(w0, w1, wide) < kq) continue;
          sum = wide.select(ks, q, kq, guess2, kth2);
          const float g = grid_.guaranteed_radius(q, w0, w1);
          sure = kth2 <= g * g;
          if (kth2 > 0.0f) guess2 = kth2;
        }
        mean_dist_[grid_.ids()[qi]] = static_cast<float>(sum / static_cast<double>(kk));
        dk_sum += std::sqrt(kth2);
      }
    }
    return dk_sum;
  }

  // Candidate points of a block of cells, structure of arrays padded for KnnSelect. The arrays
  // hold the whole cloud's worth, so a gather never resizes.
  struct Block {
    std::vector<float> x, y, z;
    std::size_t padded = 0;  // candidates incl. pads (a multiple of KnnSelect::kLanes)
    // Pads the first n candidates to a multiple of KnnSelect::kLanes.
    void pad(std::size_t n) {
      for (; n % KnnSelect::kLanes != 0; ++n) x[n] = y[n] = z[n] = KnnSelect::kPad;
      padded = n;
    }
    double select(KnnSelect& ks, const Eigen::Vector3f& q, std::size_t kq, float guess2, float& kth2) const {
      return ks.sum_roots(x.data(), y.data(), z.data(), padded, q.x(), q.y(), q.z(), kq, guess2, kth2);
    }
  };

  // Copies the points of cells [c0, c1] (contiguous x-runs of the CSR arrays) into b; returns
  // their number.
  std::size_t gather(const Eigen::Vector3i& c0, const Eigen::Vector3i& c1, Block& b) const {
    const std::size_t cap = grid_.size() + KnnSelect::kLanes + kChunk;
    if (b.x.size() < cap) {
      b.x.resize(cap);
      b.y.resize(cap);
      b.z.resize(cap);
    }
    const float *X = grid_.xs(), *Y = grid_.ys(), *Z = grid_.zs();
    float *bx = b.x.data(), *by = b.y.data(), *bz = b.z.data();
    std::size_t o = 0;
    grid_.for_each_run(c0, c1, [&](std::uint32_t s, std::uint32_t e) {
      // Whole chunks of kChunk floats (one or two for a typical run, so the loop is predictable):
      // the grid keeps kChunk floats of slack and the block's arrays too; what a chunk copies
      // beyond the run is overwritten by the next run or the pads.
      for (std::uint32_t k = s; k < e; k += kChunk) {
        std::memcpy(bx + o + (k - s), X + k, kChunk * sizeof(float));
        std::memcpy(by + o + (k - s), Y + k, kChunk * sizeof(float));
        std::memcpy(bz + o + (k - s), Z + k, kChunk * sizeof(float));
      }
      o += e - s;
    });
    b.pad(o);
    return o;
  }

  // Appends to b (after its first `n` candidates) every point outside the block [c0, c1] that
  // is closer to q than sqrt(kth2), the block's k-th distance; returns how many. Only cells that
  // overlap the box q +- sqrt(kth2) can hold one. With them, the block's candidates hold every
  // point within the block's k-th distance, so a selection over both is exact (the true k-th
  // distance can only be smaller). At an edge these cells are mostly empty: a scan of a few rows
  // instead of a wider gather and selection.
  std::size_t append_closer_outside(const Eigen::Vector3f& q, const Eigen::Vector3i& c0, const Eigen::Vector3i& c1,
                                    float kth2, std::size_t n, Block& b) const {
    const float r = std::sqrt(kth2);
    const Eigen::Vector3i b0 = grid_.cell_coords(q - Eigen::Vector3f::Constant(r));
    const Eigen::Vector3i b1 = grid_.cell_coords(q + Eigen::Vector3f::Constant(r));
    const float *X = grid_.xs(), *Y = grid_.ys(), *Z = grid_.zs();
    std::size_t o = n;
    const auto scan = [&](int y, int z, int x0, int x1) {  // cells x0..x1 of row (y, z)
      const GridIndex::Run r = grid_.run(y, z, x0, x1);
      for (std::uint32_t j = r.first; j < r.last; ++j) {
        const float ex = X[j] - q.x(), ey = Y[j] - q.y(), ez = Z[j] - q.z();
        if ((ex * ex + ey * ey) + ez * ez < kth2) {  // d^2 as KnnSelect computes it
          b.x[o] = X[j];
          b.y[o] = Y[j];
          b.z[o] = Z[j];
          ++o;
        }
      }
    };
    for (int z = b0.z(); z <= b1.z(); ++z) {
      for (int y = b0.y(); y <= b1.y(); ++y) {
        if (z < c0.z() || z > c1.z() || y < c0.y() || y > c1.y()) {
          scan(y, z, b0.x(), b1.x());
          continue;
        }
        if (b0.x() < c0.x()) scan(y, z, b0.x(), c0.x() - 1);
        if (b1.x() > c1.x()) scan(y, z, c1.x() + 1, b1.x());
      }
    }
    return o - n;
  }

  GridIndex grid_;
  static constexpr int kRing = 1;  // cells searched on each side of the query's cell
  static constexpr std::size_t kChunk = GridIndex::kSlack;  // floats per copy step of a gather
  // The selection state of one part of the cells (apply_in_parts).
  struct Part {
    KnnSelect select;
    Block cell_block, wide_block;
  };
  Part part_[kMaxParts];
  std::vector<float> mean_dist_;
  std::vector<Eigen::Vector3f> finite_;
  std::vector<std::uint32_t> finite_ids_;
  double last_mean_dk_ = 0.0;
  double threshold_ = 0.0;
};

/// The stage as the paper's chain runs it: one thread.
using StatisticalOutlierRemoval = BasicStatisticalOutlierRemoval<>;

}  // namespace asee
