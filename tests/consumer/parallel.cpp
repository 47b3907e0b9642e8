// SPDX-License-Identifier: MIT
// Downstream smoke test of asee::parallel: the two-thread outlier removal keeps what the
// one-thread stage keeps on a plane with a few far outliers.
#include <asee/parallel/parallel_outlier_removal.hpp>

#include <cstdio>
#include <vector>

int main() {
  std::vector<Eigen::Vector3f> cloud;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 40; ++j) cloud.emplace_back(0.004f * static_cast<float>(i), 0.004f * static_cast<float>(j), 0.1f);
  for (int i = 0; i < 5; ++i) cloud.emplace_back(0.05f * static_cast<float>(i), 0.3f, 0.4f);
  asee::StatisticalOutlierRemoval one;
  asee::ParallelStatisticalOutlierRemoval two;
  std::vector<std::uint32_t> kept1, kept2;
  if (one.apply(cloud, kept1).status != asee::Status::kOk) return 1;
  if (two.apply(cloud, kept2).status != asee::Status::kOk) return 1;
  if (kept1 != kept2 || kept1.size() != 1600) {
    std::fprintf(stderr, "consumer_parallel: kept %zu and %zu points, expected 1600 each\n", kept1.size(), kept2.size());
    return 1;
  }
  std::printf("asee consumer: two-thread outlier removal kept %zu of %zu points\n", kept2.size(), cloud.size());
  return 0;
}
