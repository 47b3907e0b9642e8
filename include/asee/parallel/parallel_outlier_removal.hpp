// SPDX-License-Identifier: MIT
// Stage g on two threads (opt-in): StatisticalOutlierRemoval with its cells split into two runs
// of about equal point counts, one on the caller's thread and one on a WorkerThread. The same
// neighbours and the same kept points as the one-thread stage, except that a mean distance may
// differ in its last float bits (each part starts its selection from its own first guess, which
// moves the split between the summed and the sorted roots) and so may decide a point lying
// within that rounding of the threshold. The helper thread starts on the first apply().
// Plug it into the pipeline as its Outlier stage (asee/parallel/parallel_pipeline.hpp).
#pragma once

#include "asee/parallel/worker_thread.hpp"
#include "asee/perception/statistical_outlier_removal.hpp"

#include <memory>

namespace asee {

/// Execution policy of the outlier stage (see SerialExecution): part 1 on a WorkerThread started
/// on the first run, part 0 on the caller's. A copy has no thread of its own until it first runs.
class TwoThreadExecution {
 public:
  static constexpr int parts = 2;
  TwoThreadExecution() = default;
  TwoThreadExecution(const TwoThreadExecution&) {}
  TwoThreadExecution& operator=(const TwoThreadExecution&) { return *this; }
  TwoThreadExecution(TwoThreadExecution&&) = default;
  TwoThreadExecution& operator=(TwoThreadExecution&&) = default;

  template <class Part>
  void run(Part& part) {
    if (!worker_) worker_ = std::make_unique<WorkerThread>();
    worker_->run(part);
  }

 private:
  std::unique_ptr<WorkerThread> worker_;
};

using ParallelStatisticalOutlierRemoval = BasicStatisticalOutlierRemoval<TwoThreadExecution>;

}  // namespace asee
