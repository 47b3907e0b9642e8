// SPDX-License-Identifier: MIT
// Region growing over a point set (the tip estimator's step 2): the points connected to a seed
// through neighbours within a radius, so a depth step (arm -> table) ends the region.
#pragma once

#include "asee/search/grid_index.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace asee {

class RegionGrowing {
 public:
  /// Breadth-first growth from `seed` over neighbours within r [m] of `points`, which `grid`
  /// indexes, into `region` (indices into points, in the order found; each point once).
  /// Branch-free: whether a candidate is near and new follows no pattern the CPU could predict,
  /// so each candidate is written and the region's length advances by 0 or 1.
  void grow(const std::vector<Eigen::Vector3f>& points, const GridIndex& grid, std::uint32_t seed, float r,
            std::vector<std::uint32_t>& region) {
    const std::size_t n = points.size();
    in_region_.assign(n, 0);
    region.resize(n + 1);  // each point enters once; the extra slot takes the last unused write
    region[0] = seed;
    in_region_[seed] = 1;
    std::size_t len = 1;
    const float r2 = r * r;
    const float *X = grid.xs(), *Y = grid.ys(), *Z = grid.zs();
    const std::uint32_t* id = grid.ids();
    std::uint8_t* in = in_region_.data();
    std::uint32_t* out = region.data();
    for (std::size_t head = 0; head < len; ++head) {
      const Eigen::Vector3f p = points[out[head]];
      const Eigen::Vector3i c0 = grid.cell_coords(p - Eigen::Vector3f::Constant(r));
      const Eigen::Vector3i c1 = grid.cell_coords(p + Eigen::Vector3f::Constant(r));
      grid.for_each_run(c0, c1, [&](std::uint32_t b, std::uint32_t e) {
        for (std::uint32_t j = b; j < e; ++j) {
          const float ex = X[j] - p.x(), ey = Y[j] - p.y(), ez = Z[j] - p.z();
          const std::uint8_t near = ex * ex + ey * ey + ez * ez <= r2;
          const std::uint32_t k = id[j];
          const std::uint8_t fresh = near & static_cast<std::uint8_t>(in[k] ^ 1u);
          in[k] |= near;
          out[len] = k;
          len += fresh;
        }
      });
    }
    region.resize(len);
  }

 private:
  std::vector<std::uint8_t> in_region_;  // membership flags, reused across calls
};

}  // namespace asee
