// SPDX-License-Identifier: MIT
// ParallelPerceptionPipeline (opt-in): the default perception pipeline with its outlier
// removal, the largest stage, on two threads. Every other stage, and so every result but the
// last-bit rounding ParallelStatisticalOutlierRemoval describes, is the default pipeline's.
// It uses two cores: on a two-core machine that also runs the 1 kHz robot loop, prefer the
// one-thread PerceptionPipeline<>.
#pragma once

#include "asee/parallel/parallel_outlier_removal.hpp"
#include "asee/pipeline/perception_pipeline.hpp"

namespace asee {

using ParallelPerceptionPipeline = PerceptionPipeline<ZCrop, Downsample, Fusion, ProbeExclusion, VoxelGrid,
                                                      ParallelStatisticalOutlierRemoval>;

}  // namespace asee
