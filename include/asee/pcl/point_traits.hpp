// SPDX-License-Identifier: MIT
// PCL adapter: asee's point traits for pcl::PointCloud<P> (any P with float x, y, z members,
// e.g. PointXYZ, PointXYZRGBA, PointNormal) and for its shared pointers: std::shared_ptr (PCL's
// Ptr and ConstPtr from 1.11 on) and boost::shared_ptr (PCL's Ptr and ConstPtr up to 1.10, as on
// Ubuntu 20.04 / ROS Noetic), each to a mutable or a const cloud. A null pointer is an empty
// cloud. The boost ones exist only where <boost/shared_ptr.hpp> does (PCL <= 1.10 needs it, so it
// is there with those); boost is never required. The only place besides include/asee/pcl/ where
// PCL may be included is the user's own code.
#pragma once

#include "asee/points/traits.hpp"

#include <pcl/point_cloud.h>

#include <memory>

#if __has_include(<boost/shared_ptr.hpp>)
#include <boost/shared_ptr.hpp>
#define ASEE_PCL_BOOST_SHARED_PTR 1
#endif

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

namespace detail {

/// Traits of a smart pointer `Ptr` to a pcl::PointCloud<P>: the cloud's, a null pointer empty.
template <class Ptr, class P>
struct PclCloudPtrTraits {
  using Cloud = pcl::PointCloud<P>;
  static std::size_t size(const Ptr& c) { return c ? c->size() : 0; }
  static Eigen::Vector3f point(const Ptr& c, std::size_t i) { return Traits<Cloud>::point(*c, i); }
  static FloatXyz xyz(const Ptr& c) { return c ? Traits<Cloud>::xyz(*c) : FloatXyz{}; }
  static std::size_t width(const Ptr& c) { return c ? c->width : 0; }
  static std::size_t height(const Ptr& c) { return c ? c->height : 0; }
};

}  // namespace detail

template <class P>
struct Traits<std::shared_ptr<pcl::PointCloud<P>>>
    : detail::PclCloudPtrTraits<std::shared_ptr<pcl::PointCloud<P>>, P> {};

template <class P>
struct Traits<std::shared_ptr<const pcl::PointCloud<P>>>
    : detail::PclCloudPtrTraits<std::shared_ptr<const pcl::PointCloud<P>>, P> {};

#ifdef ASEE_PCL_BOOST_SHARED_PTR
template <class P>
struct Traits<boost::shared_ptr<pcl::PointCloud<P>>>
    : detail::PclCloudPtrTraits<boost::shared_ptr<pcl::PointCloud<P>>, P> {};

template <class P>
struct Traits<boost::shared_ptr<const pcl::PointCloud<P>>>
    : detail::PclCloudPtrTraits<boost::shared_ptr<const pcl::PointCloud<P>>, P> {};
#endif

}  // namespace traits
}  // namespace asee
