// SPDX-License-Identifier: MIT
// FusedCloud: points in camera 1's frame, each tagged with the camera it came from (stage d).
#pragma once

#include "asee/points/traits.hpp"

#include <cstdint>

namespace asee {

struct FusedCloud {
  std::vector<Eigen::Vector3f> points;  ///< xyz [m] in cam1
  std::vector<std::uint8_t> camera;     ///< 1 or 2, parallel to points

  void clear() {
    points.clear();
    camera.clear();
  }
  void reserve(std::size_t n) {
    points.reserve(n);
    camera.reserve(n);
  }
  std::size_t size() const { return points.size(); }
  /// Count of points from one camera (1 or 2).
  std::size_t count_from(std::uint8_t cam) const {
    std::size_t n = 0;
    for (auto c : camera) n += (c == cam);
    return n;
  }
};

/// Of one voxel of a FusedCloud: how many points each camera gave, and where camera 2's
/// points lie against camera 1's (the mean of camera 2's minus the mean of camera 1's [m], in
/// cam1; zero unless both cameras are present). A cam1_T_cam2 error shows here as a gap.
struct VoxelCameras {
  std::uint32_t n1 = 0, n2 = 0;  ///< points from camera 1 and camera 2
  Eigen::Vector3f gap_cam1 = Eigen::Vector3f::Zero();
  float camera2_share() const { return n1 + n2 > 0 ? static_cast<float>(n2) / static_cast<float>(n1 + n2) : 0.0f; }
};

namespace traits {
template <>
struct Traits<FusedCloud> {
  static std::size_t size(const FusedCloud& c) { return c.points.size(); }
  static Eigen::Vector3f point(const FusedCloud& c, std::size_t i) { return c.points[i]; }
  static FloatXyz xyz(const FusedCloud& c) { return c.points.empty() ? FloatXyz{} : FloatXyz{c.points[0].data(), 3}; }
};
}  // namespace traits

}  // namespace asee
