// SPDX-License-Identifier: MIT
// PointView: a non-owning view of plain arrays of xyz [m], e.g. a float[N][3] buffer, a NumPy
// N x 3 array, or the x, y, z fields of a driver's struct (use the stride, in scalars).
#pragma once

#include "asee/points/traits.hpp"

namespace asee {

template <class Scalar>
struct PointView {
  const Scalar* data = nullptr;  ///< x of point 0; point i starts at data + i * stride
  std::size_t count = 0;         ///< number of points
  std::size_t stride = 3;        ///< scalars between consecutive points (>= 3)
  std::size_t width = 0;         ///< optional image width; 0 = unorganized
  std::size_t height = 0;        ///< optional image height; 0 = unorganized
};

namespace traits {
template <class S>
struct Traits<PointView<S>> {
  static std::size_t size(const PointView<S>& c) { return c.count; }
  static Eigen::Vector3f point(const PointView<S>& c, std::size_t i) {
    const S* p = c.data + i * c.stride;
    return Eigen::Vector3f(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
  }
  static FloatXyz xyz(const PointView<S>& c) {
    if constexpr (std::is_same_v<S, float>) {
      return c.data != nullptr && c.stride >= 3 ? FloatXyz{c.data, c.stride} : FloatXyz{};
    } else {
      return FloatXyz{};
    }
  }
  static std::size_t width(const PointView<S>& c) { return c.width > 0 ? c.width : c.count; }
  static std::size_t height(const PointView<S>& c) { return c.width > 0 ? c.height : (c.count > 0 ? 1 : 0); }
};
}  // namespace traits

}  // namespace asee
