// SPDX-License-Identifier: MIT
// Stage b: z-range crop in each camera's own frame (the paper, Sec. II-C: [0.02, 0.25]; the paper
// writes "cm", but the D405's range is 7-50 cm, so metres are meant). Keeps finite points with
// z_min <= z <= z_max, as pcl::PassThrough on "z" does, and returns their indices.
#pragma once

#include "asee/core/stage_result.hpp"
#include "asee/points/traits.hpp"

#include <cmath>
#include <cstdint>

namespace asee {

class ZCrop {
 public:
  struct Settings {
    float z_min = 0.02f;  ///< nearest kept depth [m]
    float z_max = 0.25f;  ///< farthest kept depth [m]
  } settings;

  /// kept receives the indices of the kept points, in input order (capacity is reused).
  template <class Cloud>
  StageResult apply(const Cloud& cloud, std::vector<std::uint32_t>& kept) const {
    kept.clear();
    StageResult r;
    const std::size_t n = cloud_size(cloud);
    r.points_in = n;
    if (!(settings.z_min <= settings.z_max) || !std::isfinite(settings.z_min) || !std::isfinite(settings.z_max)) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    if (n > 0xffffffffu) {
      r.status = Status::kCapacityExceeded;
      return r;
    }
    kept.resize(n);  // no allocation once capacity covers a frame
    std::uint32_t* out = kept.data();
    std::size_t m = 0;
    const float lo = settings.z_min, hi = settings.z_max;
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector3f p = cloud_point(cloud, i);
      // NaN z fails both comparisons; x and y must be finite too.
      const bool keep = (p.z() >= lo) & (p.z() <= hi) & std::isfinite(p.x()) & std::isfinite(p.y());
      out[m] = static_cast<std::uint32_t>(i);
      m += keep;
    }
    kept.resize(m);
    r.points_out = m;
    r.status = m > 0 ? Status::kOk : Status::kEmptyInput;
    return r;
  }
};

}  // namespace asee
