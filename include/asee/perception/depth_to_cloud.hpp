// SPDX-License-Identifier: MIT
// Stage a: depth image + pinhole intrinsics -> organized cloud in the camera frame.
// Zero (or non-finite) depth becomes an invalid point (NaN), never a point at the origin.
#pragma once

#include "asee/core/stage_result.hpp"
#include "asee/points/organized_cloud.hpp"

#include <cmath>
#include <cstdint>

namespace asee {

/// Pinhole intrinsics with the fields of RealSense's rs2_intrinsics (distortion model "none":
/// the D405's depth stream is rectified) plus the depth unit.
struct Intrinsics {
  int width = 848;             ///< image columns [px]
  int height = 480;            ///< image rows [px]
  float fx = 426.0f;           ///< focal length along u [px]
  float fy = 426.0f;           ///< focal length along v [px]
  float ppx = 424.0f;          ///< principal point u [px]
  float ppy = 240.0f;          ///< principal point v [px]
  float depth_unit = 0.0001f;  ///< metres per depth count [m]; the D405 default is 0.0001 m

  bool valid() const {
    return width > 0 && height > 0 && std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0 &&
           std::isfinite(ppx) && std::isfinite(ppy) && std::isfinite(depth_unit) && depth_unit > 0;
  }
};

/// Back-projects a depth image: p = ((u - ppx) z / fx, (v - ppy) z / fy, z), z = depth * depth_unit.
template <class DepthT = std::uint16_t>
class DepthToCloud {
 public:
  struct Settings {
    Intrinsics intrinsics;
  } settings;

  /// depth: row-major width*height pixels. out is resized to the image (reusing capacity).
  StageResult apply(const DepthT* depth, std::size_t pixel_count, OrganizedCloud& out) const {
    const Intrinsics& in = settings.intrinsics;
    StageResult r;
    r.points_in = pixel_count;
    if (!in.valid()) {
      out.resize(0, 0);
      r.status = Status::kInvalidArgument;
      return r;
    }
    const std::size_t w = static_cast<std::size_t>(in.width), h = static_cast<std::size_t>(in.height);
    if (depth == nullptr || pixel_count != w * h) {
      out.resize(0, 0);
      r.status = Status::kInvalidArgument;
      return r;
    }
    out.resize(w, h);
    const float inv_fx = 1.0f / in.fx, inv_fy = 1.0f / in.fy;
    std::size_t valid = 0;
    for (std::size_t v = 0; v < h; ++v) {
      const float yv = (static_cast<float>(v) - in.ppy) * inv_fy;
      for (std::size_t u = 0; u < w; ++u) {
        const std::size_t i = v * w + u;
        const float z = static_cast<float>(depth[i]) * in.depth_unit;
        if (!(z > 0.0f) || !std::isfinite(z)) {
          out.points[i] = invalid_point();
          continue;
        }
        out.points[i] = Eigen::Vector3f((static_cast<float>(u) - in.ppx) * inv_fx * z, yv * z, z);
        ++valid;
      }
    }
    r.points_out = valid;
    r.status = valid > 0 ? Status::kOk : Status::kEmptyInput;
    return r;
  }
};

}  // namespace asee
