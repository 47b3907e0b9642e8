// SPDX-License-Identifier: MIT
// OrganizedCloud: asee's own image-grid cloud (row-major, index = v * width + u), NaN where the
// camera gave no depth. Produced by DepthToCloud; usable by every stage through the traits.
#pragma once

#include "asee/points/traits.hpp"

#include <limits>

namespace asee {

struct OrganizedCloud {
  std::size_t width = 0;                ///< image columns [px]
  std::size_t height = 0;               ///< image rows [px]
  std::vector<Eigen::Vector3f> points;  ///< xyz [m] in the camera's frame; NaN = no depth

  /// Resize to width x height; reuses capacity, so steady-state frames of one size never allocate.
  void resize(std::size_t w, std::size_t h) {
    width = w;
    height = h;
    points.resize(w * h);
  }
  const Eigen::Vector3f& at(std::size_t u, std::size_t v) const { return points[v * width + u]; }
};

/// The point used for "no depth": all three coordinates quiet NaN.
inline Eigen::Vector3f invalid_point() {
  return Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
}

namespace traits {
template <>
struct Traits<OrganizedCloud> {
  static std::size_t size(const OrganizedCloud& c) { return c.points.size(); }
  static Eigen::Vector3f point(const OrganizedCloud& c, std::size_t i) { return c.points[i]; }
  static FloatXyz xyz(const OrganizedCloud& c) { return c.points.empty() ? FloatXyz{} : FloatXyz{c.points[0].data(), 3}; }
  static std::size_t width(const OrganizedCloud& c) { return c.width; }
  static std::size_t height(const OrganizedCloud& c) { return c.height; }
};
}  // namespace traits

}  // namespace asee
