// SPDX-License-Identifier: MIT
// Stage d: fusion (the paper, Sec. II-C). Camera 2's points are mapped into camera 1's frame with
// cam1_T_cam2 (Sec. II-B, "F_cam2^cam1") and concatenated after camera 1's, each point tagged with
// the camera it came from.
#pragma once

#include "asee/core/simd.hpp"
#include "asee/core/stage_result.hpp"
#include "asee/points/fused_cloud.hpp"

#include <Eigen/Geometry>

#include <cstdint>

namespace asee {

class Fusion {
 public:
  /// Fuses the selected points of both cameras (indices from ZCrop/Downsample); cam1_T_cam2 maps
  /// points from cam2 into cam1 [m] (the rig's; A-SEE 2.0: a 0.12544 m shift along y). Either
  /// camera may contribute nothing (a dropped camera); the status is kEmptyInput only when both do.
  template <class Cloud1, class Cloud2>
  StageResult apply(const Cloud1& cam1, const std::vector<std::uint32_t>& idx1, const Cloud2& cam2,
                    const std::vector<std::uint32_t>& idx2, const Eigen::Isometry3f& cam1_T_cam2,
                    FusedCloud& out_cam1) const {
    out_cam1.clear();
    StageResult r;
    r.points_in = idx1.size() + idx2.size();
    if (!cam1_T_cam2.matrix().allFinite()) {
      r.status = Status::kInvalidArgument;
      return r;
    }
    out_cam1.points.resize(r.points_in);
    out_cam1.camera.resize(r.points_in);
    std::size_t m = 0;
    const std::size_t n1 = cloud_size(cam1), n2 = cloud_size(cam2);
    // The selected pixels are sparse in a cloud far larger than the cache: fetch ahead.
    const FloatXyz f1 = cloud_xyz(cam1), f2 = cloud_xyz(cam2);
    for (std::size_t k = 0; k < idx1.size(); ++k) {
      const std::uint32_t i = idx1[k];
      if (f1.data != nullptr && k + kAhead < idx1.size() && idx1[k + kAhead] < n1)
        prefetch(f1.data + static_cast<std::size_t>(idx1[k + kAhead]) * f1.stride);
      if (i >= n1) continue;
      out_cam1.points[m] = cloud_point(cam1, i);
      out_cam1.camera[m++] = 1;
    }
    const Eigen::Matrix3f R = cam1_T_cam2.linear();
    const Eigen::Vector3f t = cam1_T_cam2.translation();
    for (std::size_t k = 0; k < idx2.size(); ++k) {
      const std::uint32_t i = idx2[k];
      if (f2.data != nullptr && k + kAhead < idx2.size() && idx2[k + kAhead] < n2)
        prefetch(f2.data + static_cast<std::size_t>(idx2[k + kAhead]) * f2.stride);
      if (i >= n2) continue;
      out_cam1.points[m] = R * cloud_point(cam2, i) + t;
      out_cam1.camera[m++] = 2;
    }
    out_cam1.points.resize(m);
    out_cam1.camera.resize(m);
    r.points_out = m;
    r.status = m > 0 ? Status::kOk : Status::kEmptyInput;
    return r;
  }

 private:
  static constexpr std::size_t kAhead = 64;  // selected points fetched ahead [points]
};

}  // namespace asee
