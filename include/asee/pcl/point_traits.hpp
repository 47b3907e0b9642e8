// SPDX-License-Identifier: MIT
// PCL adapter: asee's point traits for pcl::PointCloud<P> (any P with float x, y, z members,
// e.g. PointXYZ, PointXYZRGBA, PointNormal) and for its shared pointers. The only place besides
// include/asee/pcl/ where PCL may be included is the user's own code.
#pragma once

#include "asee/points/traits.hpp"

#include <pcl/point_cloud.h>

#include <memory>

namespace asee {
namespace traits {

template <class P>
struct Traits<pcl::PointCloud<P>> {
  static std::size_t size(const pcl::PointCloud<P>& c) { return c.size(); }
  static Eigen::Vector3f point(const pcl::PointCloud<P>& c, std::size_t i) {
    const P& p = c[i];
    return Eigen::Vector3f(p.x, p.y, p.z);
  }
  /// x, y, z as consecutive floats in each point (PCL's PCL_ADD_POINT4D layout), checked on the
  /// first point; any other layout reads point by point.
  static FloatXyz xyz(const pcl::PointCloud<P>& c) {
    if (c.empty() || sizeof(P) % sizeof(float) != 0) return FloatXyz{};
    const P& p = c.points[0];
    const char* x = reinterpret_cast<const char*>(&p.x);
    if (reinterpret_cast<const char*>(&p.y) - x != 4 || reinterpret_cast<const char*>(&p.z) - x != 8) return FloatXyz{};
    return FloatXyz{&p.x, sizeof(P) / sizeof(float)};
  }
  static std::size_t width(const pcl::PointCloud<P>& c) { return c.width; }
  static std::size_t height(const pcl::PointCloud<P>& c) { return c.height; }
};

template <class P>
struct Traits<std::shared_ptr<pcl::PointCloud<P>>> {
  using Cloud = std::shared_ptr<pcl::PointCloud<P>>;
  static std::size_t size(const Cloud& c) { return c ? c->size() : 0; }
  static Eigen::Vector3f point(const Cloud& c, std::size_t i) { return Traits<pcl::PointCloud<P>>::point(*c, i); }
  static FloatXyz xyz(const Cloud& c) { return c ? Traits<pcl::PointCloud<P>>::xyz(*c) : FloatXyz{}; }
  static std::size_t width(const Cloud& c) { return c ? c->width : 0; }
  static std::size_t height(const Cloud& c) { return c ? c->height : 0; }
};

template <class P>
struct Traits<std::shared_ptr<const pcl::PointCloud<P>>> {
  using Cloud = std::shared_ptr<const pcl::PointCloud<P>>;
  static std::size_t size(const Cloud& c) { return c ? c->size() : 0; }
  static Eigen::Vector3f point(const Cloud& c, std::size_t i) { return Traits<pcl::PointCloud<P>>::point(*c, i); }
  static FloatXyz xyz(const Cloud& c) { return c ? Traits<pcl::PointCloud<P>>::xyz(*c) : FloatXyz{}; }
  static std::size_t width(const Cloud& c) { return c ? c->width : 0; }
  static std::size_t height(const Cloud& c) { return c ? c->height : 0; }
};

}  // namespace traits
}  // namespace asee
