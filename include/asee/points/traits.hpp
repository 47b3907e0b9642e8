// SPDX-License-Identifier: MIT
// The point-traits layer: the only way asee's algorithms touch points.
//
// A cloud type C is usable by every stage once asee::traits::Traits<C> provides
//   static std::size_t size(const C&);                        // number of points (width*height if organized)
//   static Eigen::Vector3f point(const C&, std::size_t i);     // xyz [m]; NaN marks "no depth"
// and, for organized (image-grid) clouds, additionally
//   static std::size_t width(const C&);  static std::size_t height(const C&);  // index = v*width + u
// and, optionally, for clouds whose coordinates are floats in memory (lets stages use SIMD)
//   static FloatXyz xyz(const C&);  // x, y, z of point i at data[i * stride + 0, 1, 2]; data null: no
// Built-in specializations: std::vector of Eigen 3- or 4-vectors (float or double), asee::PointView
// (plain arrays with a stride) and asee::OrganizedCloud. include/asee/pcl/point_traits.hpp adds
// pcl::PointCloud<P> for any P with x, y, z members.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <type_traits>
#include <vector>

namespace asee {

/// Float coordinates in memory: point i's x, y, z at data[i * stride + 0, 1, 2] [m]. A null data
/// means the cloud cannot give them (stages then read points one by one).
struct FloatXyz {
  const float* data = nullptr;
  std::size_t stride = 0;  ///< floats between consecutive points (>= 3)
};

namespace traits {

template <class Cloud, class Enable = void>
struct Traits;  // specialize for your cloud type

template <class Cloud, class = void>
struct HasGrid : std::false_type {};
template <class Cloud>
struct HasGrid<Cloud, std::void_t<decltype(Traits<Cloud>::width(std::declval<const Cloud&>())),
                                  decltype(Traits<Cloud>::height(std::declval<const Cloud&>()))>>
    : std::true_type {};

template <class Cloud, class = void>
struct HasXyz : std::false_type {};
template <class Cloud>
struct HasXyz<Cloud, std::void_t<decltype(Traits<Cloud>::xyz(std::declval<const Cloud&>()))>> : std::true_type {};

// std::vector<Eigen::Matrix<S, N, 1>> for N = 3 or 4 (the 4th component is ignored).
template <class S, int N, int Opt, class Alloc>
struct Traits<std::vector<Eigen::Matrix<S, N, 1, Opt, N, 1>, Alloc>, std::enable_if_t<(N == 3 || N == 4)>> {
  using Cloud = std::vector<Eigen::Matrix<S, N, 1, Opt, N, 1>, Alloc>;
  static std::size_t size(const Cloud& c) { return c.size(); }
  static Eigen::Vector3f point(const Cloud& c, std::size_t i) { return c[i].template head<3>().template cast<float>(); }
  static FloatXyz xyz(const Cloud& c) {
    if constexpr (std::is_same_v<S, float>) {
      return c.empty() ? FloatXyz{} : FloatXyz{c[0].data(), static_cast<std::size_t>(N)};
    } else {
      return FloatXyz{};
    }
  }
};

}  // namespace traits

/// Number of points (for organized clouds: width * height, invalid pixels included).
template <class Cloud>
std::size_t cloud_size(const Cloud& c) {
  return traits::Traits<Cloud>::size(c);
}

/// Point i [m], in the cloud's own frame. May be non-finite for an invalid organized pixel.
template <class Cloud>
Eigen::Vector3f cloud_point(const Cloud& c, std::size_t i) {
  return traits::Traits<Cloud>::point(c, i);
}

/// The cloud's float coordinates in memory, or a null FloatXyz when its type cannot give them.
template <class Cloud>
FloatXyz cloud_xyz(const Cloud& c) {
  if constexpr (traits::HasXyz<Cloud>::value) {
    return traits::Traits<Cloud>::xyz(c);
  } else {
    return FloatXyz{};
  }
}

/// True when the type carries an image grid (width, height).
template <class Cloud>
inline constexpr bool has_grid_v = traits::HasGrid<Cloud>::value;

/// Grid width: the image width for organized clouds, the point count otherwise.
template <class Cloud>
std::size_t cloud_width(const Cloud& c) {
  if constexpr (has_grid_v<Cloud>) {
    return traits::Traits<Cloud>::width(c);
  } else {
    return cloud_size(c);
  }
}

/// Grid height: the image height for organized clouds, 1 otherwise.
template <class Cloud>
std::size_t cloud_height(const Cloud& c) {
  if constexpr (has_grid_v<Cloud>) {
    return traits::Traits<Cloud>::height(c);
  } else {
    return cloud_size(c) > 0 ? 1 : 0;
  }
}

/// True when the cloud is an image grid with more than one row (as PCL's isOrganized()).
/// width * height must equal size() exactly: a width and height whose product wraps around
/// (hostile or corrupt metadata) do not describe the cloud.
template <class Cloud>
bool is_organized(const Cloud& c) {
  const std::size_t w = cloud_width(c), h = cloud_height(c), n = cloud_size(c);
  return h > 1 && w > 0 && n % w == 0 && n / w == h;
}

/// True when all three coordinates are finite.
inline bool is_finite_point(const Eigen::Vector3f& p) { return p.allFinite(); }

}  // namespace asee
