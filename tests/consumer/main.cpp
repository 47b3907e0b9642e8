// SPDX-License-Identifier: MIT
// Downstream smoke test: includes the umbrella header with Eigen only (no PCL) and runs a stage.
#include <asee/asee.hpp>

// The umbrella header needs Eigen only: the file readers (asee::io, nlohmann_json) stay out.
#if defined(NLOHMANN_JSON_VERSION_MAJOR)
#error "asee/asee.hpp pulled in nlohmann_json; it must need Eigen only"
#endif

#include <cstdio>
#include <vector>

int main() {
  static_assert(ASEE_VERSION_MAJOR >= 0, "version macros are visible");
  std::vector<Eigen::Vector3f> cloud;
  for (int i = 0; i < 100; ++i) cloud.emplace_back(0.001f * static_cast<float>(i), 0.0f, 0.1f);
  if (asee::cloud_size(cloud) != 100) return 1;
  std::printf("asee %s consumer: %zu points seen through the traits layer\n", ASEE_VERSION_STRING,
              asee::cloud_size(cloud));
  return 0;
}
