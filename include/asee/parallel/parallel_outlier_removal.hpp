// SPDX-License-Identifier: MIT
// Stage g on two threads (opt-in): StatisticalOutlierRemoval with its cells split into two runs
// of about equal point counts, one on the caller's thread and one on a WorkerThread. The same
// neighbours and the same kept points as the one-thread stage, except that a mean distance may
// differ in its last float bits (each part starts its selection from its own first guess, which
// moves the split between the summed and the sorted roots) and so may decide a point lying
// within that rounding of the threshold. The helper thread starts on the first apply().
// Plug it into the pipeline as its Outlier policy (asee/parallel/parallel_pipeline.hpp).
#pragma once

#include "asee/parallel/worker_thread.hpp"
#include "asee/perception/statistical_outlier_removal.hpp"

#include <memory>

namespace asee {

class ParallelStatisticalOutlierRemoval : public StatisticalOutlierRemoval {
 public:
  ParallelStatisticalOutlierRemoval() = default;
  // A copy has the same settings and its own helper thread (started on its first apply()).
  ParallelStatisticalOutlierRemoval(const ParallelStatisticalOutlierRemoval& o) : StatisticalOutlierRemoval(o) {}
  ParallelStatisticalOutlierRemoval& operator=(const ParallelStatisticalOutlierRemoval& o) {
    StatisticalOutlierRemoval::operator=(o);
    return *this;
  }
  ParallelStatisticalOutlierRemoval(ParallelStatisticalOutlierRemoval&&) = default;
  ParallelStatisticalOutlierRemoval& operator=(ParallelStatisticalOutlierRemoval&&) = default;

  /// As StatisticalOutlierRemoval::apply, on two threads.
  StageResult apply(const std::vector<Eigen::Vector3f>& points, std::vector<std::uint32_t>& kept) {
    if (!worker_) worker_ = std::make_unique<WorkerThread>();
    WorkerThread& w = *worker_;
    return apply_in_parts(points, kept, 2, [&w](auto& part) { w.run(part); });
  }

 private:
  std::unique_ptr<WorkerThread> worker_;
};

}  // namespace asee
