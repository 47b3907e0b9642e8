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

namespace traits {
template <>
struct Traits<FusedCloud> {
  static std::size_t size(const FusedCloud& c) { return c.points.size(); }
  static Eigen::Vector3f point(const FusedCloud& c, std::size_t i) { return c.points[i]; }
  static FloatXyz xyz(const FusedCloud& c) { return c.points.empty() ? FloatXyz{} : FloatXyz{c.points[0].data(), 3}; }
};
}  // namespace traits

}  // namespace asee
